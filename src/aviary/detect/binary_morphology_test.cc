#include "aviary/detect/binary_morphology.h"

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace aviary {
namespace {

// A random CV_8UC1 image of 0 and 255 with about `density` of its pixels set, in blobs as
// well as specks when `blobs` (a few discs), so that openings and closings have edges to
// work on.
cv::Mat RandomBinary(int rows, int cols, double density, bool blobs, std::mt19937* rng) {
  cv::Mat image(rows, cols, CV_8UC1);
  std::bernoulli_distribution on(density);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) image.at<std::uint8_t>(r, c) = on(*rng) ? 255 : 0;
  }
  if (blobs) {
    std::uniform_int_distribution<int> x(0, cols - 1), y(0, rows - 1), radius(1, 12);
    for (int k = 0; k < 6; ++k) {
      cv::circle(image, {x(*rng), y(*rng)}, radius(*rng), cv::Scalar(255), cv::FILLED);
    }
  }
  return image;
}

int Differences(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::compare(a, b, diff, cv::CMP_NE);
  return cv::countNonZero(diff);
}

TEST(BitImage, PacksAtTheThresholdAndUnpacksTo0And255) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> value(0, 255);
  for (const cv::Size size :
       {cv::Size(1, 1), cv::Size(15, 3), cv::Size(16, 2), cv::Size(17, 4), cv::Size(63, 5),
        cv::Size(64, 3), cv::Size(65, 2), cv::Size(200, 7)}) {
    cv::Mat image(size, CV_8UC1);
    for (int r = 0; r < image.rows; ++r) {
      for (int c = 0; c < image.cols; ++c) image.at<std::uint8_t>(r, c) = value(rng);
    }
    image.at<std::uint8_t>(0, 0) = 255;
    for (const int threshold : {0, 1, 127, 200, 254, 255}) {
      BitImage bits;
      bits.Pack(image, static_cast<std::uint8_t>(threshold));
      ASSERT_EQ(bits.rows(), size.height);
      ASSERT_EQ(bits.cols(), size.width);
      cv::Mat out;
      bits.Unpack(&out);
      const cv::Mat expected = image > threshold;
      ASSERT_EQ(Differences(out, expected), 0)
          << size.width << "x" << size.height << " threshold " << threshold;
    }
  }
}

TEST(BitImage, AnEmptyImageStaysEmpty) {
  BitImage bits;
  bits.Pack(cv::Mat(0, 0, CV_8UC1));
  BinaryMorphology(cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5})).Close(&bits);
  cv::Mat out;
  bits.Unpack(&out);
  EXPECT_TRUE(out.empty());
}

TEST(BinaryMorphology, SupportsOneRunPerKernelRowOnly) {
  EXPECT_TRUE(BinaryMorphology::Supports(cv::getStructuringElement(cv::MORPH_ELLIPSE, {51, 51})));
  EXPECT_TRUE(BinaryMorphology::Supports(cv::getStructuringElement(cv::MORPH_CROSS, {3, 3})));
  EXPECT_TRUE(BinaryMorphology::Supports(cv::Mat::ones(3, 127, CV_8UC1)));
  EXPECT_FALSE(BinaryMorphology::Supports(cv::Mat::ones(3, 129, CV_8UC1)));  // 64 from the anchor
  EXPECT_FALSE(BinaryMorphology::Supports(cv::Mat::zeros(3, 3, CV_8UC1)));
  EXPECT_FALSE(BinaryMorphology::Supports(cv::Mat::ones(3, 3, CV_32F)));
  cv::Mat gap = cv::Mat::ones(3, 3, CV_8UC1);
  gap.at<std::uint8_t>(1, 1) = 0;  // row 1 is two runs
  EXPECT_FALSE(BinaryMorphology::Supports(gap));
}

// Every operation, on images of widths around the word size and kernels of every shape the
// detector can be given (ellipses of any side, crosses, rectangles, an even side and an
// anchor off the centre), against cv::erode / cv::dilate / cv::morphologyEx pixel for pixel.
TEST(BinaryMorphology, SameAsOpenCv) {
  struct Kernel {
    std::string name;
    cv::Mat element;
    cv::Point anchor{-1, -1};
  };
  std::vector<Kernel> kernels;
  for (int side : {1, 2, 3, 4, 5, 7, 9, 51}) {
    kernels.push_back({fmt::format("ellipse {}", side),
                       cv::getStructuringElement(cv::MORPH_ELLIPSE, {side, side})});
  }
  kernels.push_back({"cross 3", cv::getStructuringElement(cv::MORPH_CROSS, {3, 3})});
  kernels.push_back({"cross 5x3", cv::getStructuringElement(cv::MORPH_CROSS, {5, 3})});
  kernels.push_back({"rect 5x1", cv::Mat::ones(1, 5, CV_8UC1)});
  kernels.push_back({"rect 1x5", cv::Mat::ones(5, 1, CV_8UC1)});
  kernels.push_back({"rect 3x3 at (0, 0)", cv::Mat::ones(3, 3, CV_8UC1), {0, 0}});
  kernels.push_back(
      {"ellipse 5 at (1, 3)", cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}), {1, 3}});
  kernels.push_back({"rect 127x2", cv::Mat::ones(2, 127, CV_8UC1)});
  std::mt19937 rng(11);
  int checked = 0;
  for (const cv::Size size :
       {cv::Size(1, 1), cv::Size(70, 1), cv::Size(1, 9), cv::Size(2, 3), cv::Size(63, 7),
        cv::Size(64, 13), cv::Size(65, 40), cv::Size(127, 37), cv::Size(128, 50), cv::Size(129, 33),
        cv::Size(200, 60), cv::Size(960, 120)}) {
    for (const double density : {0.03, 0.5, 0.97}) {
      const cv::Mat image = RandomBinary(size.height, size.width, density, density < 0.5, &rng);
      for (const Kernel& k : kernels) {
        for (const int op : {cv::MORPH_ERODE, cv::MORPH_DILATE, cv::MORPH_OPEN, cv::MORPH_CLOSE}) {
          cv::Mat expected;
          cv::morphologyEx(image, expected, op, k.element, k.anchor);
          BitImage bits;
          bits.Pack(image);
          BinaryMorphology morphology(k.element, k.anchor);
          if (op == cv::MORPH_ERODE) morphology.Erode(&bits);
          if (op == cv::MORPH_DILATE) morphology.Dilate(&bits);
          if (op == cv::MORPH_OPEN) morphology.Open(&bits);
          if (op == cv::MORPH_CLOSE) morphology.Close(&bits);
          cv::Mat out;
          bits.Unpack(&out);
          ASSERT_EQ(Differences(out, expected), 0) << k.name << ", op " << op << ", " << size.width
                                                   << "x" << size.height << ", density " << density;
          ++checked;
        }
      }
    }
  }
  EXPECT_EQ(checked, 12 * 3 * 15 * 4);
}

// One object applied to images of different sizes in turn (the scratch rows are resized).
TEST(BinaryMorphology, ReusedAcrossSizes) {
  const cv::Mat element = cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5});
  BinaryMorphology morphology(element);
  std::mt19937 rng(3);
  BitImage bits;
  for (const cv::Size size : {cv::Size(300, 80), cv::Size(20, 10), cv::Size(130, 200)}) {
    const cv::Mat image = RandomBinary(size.height, size.width, 0.2, true, &rng);
    cv::Mat expected;
    cv::morphologyEx(image, expected, cv::MORPH_CLOSE, element);
    bits.Pack(image);
    morphology.Close(&bits);
    cv::Mat out;
    bits.Unpack(&out);
    EXPECT_EQ(Differences(out, expected), 0) << size.width << "x" << size.height;
  }
}

// The components of weak | strong that hold a strong pixel, from OpenCV's labels.
cv::Mat ReferenceHysteresis(const cv::Mat& strong, const cv::Mat& weak) {
  const cv::Mat both = strong | weak;
  cv::Mat labels;
  const int n = cv::connectedComponents(both, labels, 8, CV_32S);
  std::vector<char> keep(n, 0);
  for (int r = 0; r < both.rows; ++r) {
    for (int c = 0; c < both.cols; ++c) {
      if (strong.at<std::uint8_t>(r, c)) keep[labels.at<int>(r, c)] = 1;
    }
  }
  cv::Mat out = cv::Mat::zeros(both.size(), CV_8UC1);
  for (int r = 0; r < both.rows; ++r) {
    for (int c = 0; c < both.cols; ++c) {
      const int l = labels.at<int>(r, c);
      if (l > 0 && keep[l]) out.at<std::uint8_t>(r, c) = 255;
    }
  }
  return out;
}

// Against OpenCV's connected components: sparse and dense images, runs across word
// boundaries and row ends, components joined only diagonally, strong pixels alone.
TEST(Hysteresis, SameAsTheComponentsThatHoldAStrongPixel) {
  std::mt19937 rng(17);
  Hysteresis hysteresis;
  int kept_pixels = 0, weak_pixels = 0;
  for (const cv::Size size :
       {cv::Size(1, 1), cv::Size(64, 1), cv::Size(1, 30), cv::Size(63, 9), cv::Size(65, 17),
        cv::Size(128, 40), cv::Size(130, 33), cv::Size(300, 100), cv::Size(960, 60)}) {
    for (const double density : {0.02, 0.3, 0.6, 0.9}) {
      const cv::Mat weak = RandomBinary(size.height, size.width, density, density < 0.5, &rng);
      const cv::Mat strong = RandomBinary(size.height, size.width, 0.01, false, &rng);
      BitImage s, w, kept;
      s.Pack(strong);
      w.Pack(weak);
      hysteresis.KeepTouching(s, w, &kept);
      cv::Mat out;
      kept.Unpack(&out);
      const cv::Mat expected = ReferenceHysteresis(strong, weak);
      ASSERT_EQ(Differences(out, expected), 0)
          << size.width << "x" << size.height << ", density " << density;
      kept_pixels += cv::countNonZero(expected);
      weak_pixels += cv::countNonZero(weak | strong);
    }
  }
  // Not a trivial pass: some of the union is kept, and not all of it.
  EXPECT_GT(kept_pixels, 0);
  EXPECT_LT(kept_pixels, weak_pixels);
}

TEST(Hysteresis, DiagonalNeighboursJoinAndGapsDoNot) {
  cv::Mat strong = cv::Mat::zeros(4, 130, CV_8UC1), weak = strong.clone();
  strong.at<std::uint8_t>(0, 63) = 255;
  weak.at<std::uint8_t>(1, 64) = 255;  // diagonal to the strong pixel, across a word boundary
  weak.at<std::uint8_t>(2, 65) = 255;  // diagonal again
  weak.at<std::uint8_t>(3, 67) = 255;  // two columns away: apart
  weak.row(0).colRange(100, 130).setTo(255);  // a run to the row's end, touching nothing
  BitImage s, w, kept;
  s.Pack(strong);
  w.Pack(weak);
  Hysteresis hysteresis;
  hysteresis.KeepTouching(s, w, &kept);
  cv::Mat out;
  kept.Unpack(&out);
  EXPECT_EQ(out.at<std::uint8_t>(0, 63), 255);
  EXPECT_EQ(out.at<std::uint8_t>(1, 64), 255);
  EXPECT_EQ(out.at<std::uint8_t>(2, 65), 255);
  EXPECT_EQ(out.at<std::uint8_t>(3, 67), 0);
  EXPECT_EQ(cv::countNonZero(out), 3);
}

TEST(BitImage, AndNotClearsTheOthersPixels) {
  std::mt19937 rng(23);
  const cv::Mat a = RandomBinary(37, 150, 0.5, false, &rng);
  const cv::Mat b = RandomBinary(37, 150, 0.5, false, &rng);
  BitImage x, y;
  x.Pack(a);
  y.Pack(b);
  x.AndNot(y);
  cv::Mat out;
  x.Unpack(&out);
  EXPECT_EQ(Differences(out, a & ~b), 0);
}

// Every range of a 200-column row against a row of bytes: set, then asked for.
TEST(BitRanges, SetAndAskEveryRange) {
  for (int begin = 0; begin <= 200; begin += 7) {
    for (int end = begin - 3; end <= 200; end += 5) {
      std::vector<std::uint64_t> row(4, 0);
      SetBits(row.data(), begin, std::max(end, 0));
      for (int c = 0; c < 200; ++c) {
        const bool set = row[c / 64] >> (c % 64) & 1;
        ASSERT_EQ(set, c >= begin && c < end) << begin << ".." << end << " column " << c;
        ASSERT_EQ(AnyBits(row.data(), c, c + 1), set);
      }
      EXPECT_EQ(AnyBits(row.data(), 0, 200), end > begin);
    }
  }
}

}  // namespace
}  // namespace aviary
