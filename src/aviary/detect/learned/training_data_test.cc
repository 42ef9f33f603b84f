#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "aviary/detect/learned/training.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::ErrorOf;

TEST(TargetsFromInstances, TouchingBirdsGetSeparateCoresAndTinyBirdsKeepTheirPixels) {
  cv::Mat ids = cv::Mat::zeros(20, 30, CV_8UC1);
  ids(cv::Rect(2, 2, 5, 5)).setTo(1);   // birds 1 and 2 touch along a column
  ids(cv::Rect(7, 2, 5, 5)).setTo(2);
  ids.at<uchar>(15, 25) = 3;            // one pixel: no interior
  cv::Mat bird, core;
  TargetsFromInstances(ids, &bird, &core);
  EXPECT_EQ(cv::countNonZero(bird), 51);
  // Each 5x5 bird erodes to its 3x3 interior; the cores do not touch.
  EXPECT_EQ(cv::countNonZero(core(cv::Rect(2, 2, 5, 5))), 9);
  EXPECT_EQ(cv::countNonZero(core(cv::Rect(7, 2, 5, 5))), 9);
  EXPECT_EQ(core.at<uchar>(4, 6), 0);
  EXPECT_EQ(core.at<uchar>(4, 7), 0);
  EXPECT_EQ(core.at<uchar>(15, 25), 1);
}

TEST(TargetsFromInstances, DeeperErosionShrinksCoresAndSmallBirdsKeepTheirDeepestPixels) {
  cv::Mat ids = cv::Mat::zeros(30, 40, CV_8UC1);
  ids(cv::Rect(2, 2, 9, 7)).setTo(1);    // 9x7: eroded by 2 -> 5x3
  ids(cv::Rect(11, 2, 9, 7)).setTo(2);   // touching bird 1 along a column
  ids(cv::Rect(25, 20, 4, 4)).setTo(3);  // 4x4: depth at most 1 -> its 2x2 centre
  cv::Mat bird, core;
  TargetsFromInstances(ids, &bird, &core, 2);
  EXPECT_EQ(cv::countNonZero(bird), 63 + 63 + 16);
  EXPECT_EQ(cv::countNonZero(core(cv::Rect(2, 2, 9, 7))), 15);
  EXPECT_EQ(cv::countNonZero(core(cv::Rect(4, 4, 5, 3))), 15);
  EXPECT_EQ(cv::countNonZero(core(cv::Rect(11, 2, 9, 7))), 15);
  EXPECT_EQ(cv::countNonZero(core(cv::Rect(25, 20, 4, 4))), 4);
  EXPECT_EQ(cv::countNonZero(core(cv::Rect(26, 21, 2, 2))), 4);
  // The gap between the touching birds' cores is 4 columns (two eroded from each side).
  for (int c = 9; c <= 12; ++c) EXPECT_EQ(core.at<uchar>(5, c), 0) << c;
  // Erosion 1 is the one-pixel rule of the test above.
  TargetsFromInstances(ids, &bird, &core, 1);
  EXPECT_EQ(cv::countNonZero(core(cv::Rect(2, 2, 9, 7))), 35);
  EXPECT_EQ(cv::countNonZero(core(cv::Rect(25, 20, 4, 4))), 4);
}

TEST(InstancesFromMaps, SplitsTouchingBirdsAtTheirCores) {
  cv::Mat bird = cv::Mat::zeros(20, 30, CV_32F), core = cv::Mat::zeros(20, 30, CV_32F);
  bird(cv::Rect(2, 2, 10, 5)).setTo(0.9);
  core(cv::Rect(3, 3, 3, 3)).setTo(0.9);
  core(cv::Rect(8, 3, 3, 3)).setTo(0.9);
  bird(cv::Rect(20, 10, 4, 4)).setTo(0.7);  // a bird without a core: an instance of its own
  LearnedModelInfo info;
  info.min_area = 3;
  const auto masks = InstancesFromMaps(bird, core, info, camera_t(1), frame_t(7));
  ASSERT_EQ(masks.size(), 3u);
  EXPECT_EQ(masks[0].area() + masks[1].area(), 50);
  EXPECT_NEAR(masks[0].area(), 25, 5);
  EXPECT_EQ(masks[2].area(), 16);
  EXPECT_NEAR(masks[0].score, 0.9, 1e-5);
  EXPECT_NEAR(masks[2].score, 0.7, 1e-5);
  EXPECT_EQ(masks[0].source, InstanceMask::kCnn);
  EXPECT_EQ(masks[2].camera, camera_t(1));
  EXPECT_EQ(masks[2].frame, frame_t(7));
  info.min_area = 20;  // the small one goes
  EXPECT_EQ(InstancesFromMaps(bird, core, info, camera_t(1), frame_t(7)).size(), 2u);
}

TEST(CentreTargetsFromInstances, PeaksAtEachCentroidAndOffsetsPointAtIt) {
  cv::Mat ids = cv::Mat::zeros(20, 30, CV_8UC1);
  ids(cv::Rect(2, 2, 5, 5)).setTo(1);  // centroid (4, 4)
  ids(cv::Rect(7, 2, 5, 5)).setTo(2);  // touching bird 1: centroid (9, 4)
  cv::Mat heat, offset;
  CentreTargetsFromInstances(ids, 2.0, &heat, &offset);
  ASSERT_EQ(heat.type(), CV_32F);
  ASSERT_EQ(offset.type(), CV_32FC2);
  EXPECT_EQ(heat.at<float>(4, 4), 1.0f);
  EXPECT_EQ(heat.at<float>(4, 9), 1.0f);
  // A Gaussian of sigma 2: one pixel off the centre exp(-1/8), two exp(-4/8); the maximum of
  // the two birds' where they overlap; 0 beyond 3 sigma.
  EXPECT_NEAR(heat.at<float>(4, 5), std::exp(-1.0 / 8), 1e-6);
  EXPECT_NEAR(heat.at<float>(6, 4), std::exp(-4.0 / 8), 1e-6);
  EXPECT_NEAR(heat.at<float>(4, 6), std::exp(-4.0 / 8), 1e-6);  // 2 from bird 1, 3 from bird 2
  EXPECT_EQ(heat.at<float>(15, 25), 0.0f);
  EXPECT_EQ(offset.at<cv::Vec2f>(2, 2), cv::Vec2f(2, 2));
  EXPECT_EQ(offset.at<cv::Vec2f>(4, 6), cv::Vec2f(-2, 0));  // bird 1's rightmost column
  EXPECT_EQ(offset.at<cv::Vec2f>(4, 7), cv::Vec2f(2, 0));   // bird 2's leftmost
  EXPECT_EQ(offset.at<cv::Vec2f>(15, 25), cv::Vec2f(0, 0));
}

// Two birds that overlap in the image make one bird component: the heat map's two peaks seed
// two instances and the offsets draw the line between them (here 7 and 3 columns, where the
// nearest seed alone would cut 5 and 5); a bird whose heat map has one peak is one instance
// however many blobs its core would have; a component whose heat stays under the threshold is
// an instance of its own.
// A crop cut from a square of another side (scale jitter) keeps its targets with its frame:
// the bird mask scales with the image, and every bird pixel's offset still points at the
// bird's centroid, in the crop's pixels.
TEST(CutTrainingCrop, ResizedCropsKeepTheirTargetsTogether) {
  cv::Mat ids = cv::Mat::zeros(80, 100, CV_8UC1);
  cv::ellipse(ids, cv::Point(50, 40), cv::Size(14, 7), 20, 0, 360, cv::Scalar(1), cv::FILLED);
  TrainingImage image;
  image.bgr = cv::Mat(ids.size(), CV_8UC3, cv::Scalar(180, 170, 160));
  image.bgr.setTo(cv::Scalar(40, 50, 60), ids);
  TargetsFromInstances(ids, &image.bird, &image.core);
  CentreTargetsFromInstances(ids, 3, &image.centre, &image.offset);
  const cv::Moments m = cv::moments(ids, true);
  const cv::Point2d centroid(m.m10 / m.m00, m.m01 / m.m00);
  const cv::Rect source(18, 8, 64, 64);
  for (int crop : {32, 64, 128}) {
    const TrainingCrop cut = CutTrainingCrop(image, source, crop, false, true);
    for (const cv::Mat* map : {&cut.bgr, &cut.bird, &cut.heat, &cut.offset}) {
      EXPECT_EQ(map->size(), cv::Size(crop, crop)) << crop;
    }
    const double scale = crop / 64.0;
    EXPECT_NEAR(cv::countNonZero(cut.bird), m.m00 * scale * scale, 0.15 * m.m00 * scale * scale)
        << crop;
    // The bird's centre in the crop's pixels (pixel centres map as (x + 0.5) s - 0.5).
    const cv::Point2d expected((centroid.x - source.x + 0.5) * scale - 0.5,
                               (centroid.y - source.y + 0.5) * scale - 0.5);
    double worst = 0;
    for (int r = 0; r < crop; ++r) {
      for (int c = 0; c < crop; ++c) {
        if (!cut.bird.at<uchar>(r, c)) continue;
        const cv::Vec2f o = cut.offset.at<cv::Vec2f>(r, c);
        worst = std::max(worst, std::hypot(c + o[0] - expected.x, r + o[1] - expected.y));
      }
    }
    EXPECT_LE(worst, 1.5) << crop;  // a nearest-neighbour pixel's worth at twice the size
    double peak = 0;
    cv::Point at;
    cv::minMaxLoc(cut.heat, nullptr, &peak, nullptr, &at);
    EXPECT_LE(std::hypot(at.x - expected.x, at.y - expected.y), 1.5) << crop;
  }
  // Mirrored at the same size: the masks mirrored, the offsets left for the training to negate.
  const TrainingCrop plain = CutTrainingCrop(image, source, 64, false, true);
  const TrainingCrop mirrored = CutTrainingCrop(image, source, 64, true, true);
  cv::Mat back;
  cv::flip(mirrored.bird, back, 1);
  EXPECT_EQ(cv::countNonZero(back != plain.bird), 0);
  cv::flip(mirrored.offset, back, 1);
  EXPECT_EQ(cv::norm(back, plain.offset, cv::NORM_INF), 0);
}

TEST(BirdCropSampler, DrawsBirdsByTheirAreaToThePower) {
  // Two birds: 400 pixels (a 20x20 square) and 25 (5x5), apart.
  cv::Mat bird = cv::Mat::zeros(60, 80, CV_8UC1);
  bird(cv::Rect(5, 5, 20, 20)).setTo(1);
  bird(cv::Rect(50, 30, 5, 5)).setTo(1);
  const cv::Rect small(50, 30, 5, 5);
  // The share of draws on the small bird: 25 / 425 by pixel, 1/2 by bird, 5 / 25 at 0.5.
  for (const auto& [power, share] : {std::pair{1.0, 25.0 / 425}, {0.0, 0.5}, {0.5, 5.0 / 25}}) {
    BirdCropSampler sampler(bird, power);
    ASSERT_EQ(sampler.birds(), 2);
    std::mt19937 rng(3);
    int on_small = 0;
    const int draws = 20000;
    for (int k = 0; k < draws; ++k) {
      const cv::Point p = sampler.Draw(rng);
      ASSERT_EQ(bird.at<uchar>(p), 1) << p;  // always a bird pixel
      on_small += small.contains(p);
    }
    // Binomial standard deviation at 20,000 draws is at most 0.0036: 0.015 is four of them.
    EXPECT_NEAR(on_small / double(draws), share, 0.015) << "power " << power;
  }
  EXPECT_TRUE(BirdCropSampler(cv::Mat::zeros(8, 8, CV_8UC1), 0).empty());
}

TEST(InstancesFromCentres, SplitsAComponentByItsPeaksAlongTheOffsets) {
  LearnedMaps maps;
  maps.bird = cv::Mat::zeros(20, 40, CV_32F);
  maps.core = cv::Mat::zeros(20, 40, CV_32F);
  maps.offset_x = cv::Mat::zeros(20, 40, CV_32F);
  maps.offset_y = cv::Mat::zeros(20, 40, CV_32F);
  maps.peak_radius = 2;
  maps.bird(cv::Rect(2, 2, 10, 5)).setTo(0.9);  // columns 2..11, rows 2..6
  maps.core.at<float>(4, 4) = 0.8;              // peaks at (4, 4) and (9, 4)
  maps.core(cv::Rect(9, 4, 1, 1)).setTo(0.7);
  maps.core.at<float>(4, 5) = 0.3;  // lower than its neighbour: not a peak
  for (int r = 2; r <= 6; ++r) {
    for (int c = 2; c <= 11; ++c) {
      const int cx = c <= 8 ? 4 : 9;  // columns 2..8 belong to the left bird
      maps.offset_x.at<float>(r, c) = static_cast<float>(cx - c);
      maps.offset_y.at<float>(r, c) = static_cast<float>(4 - r);
    }
  }
  maps.bird(cv::Rect(20, 2, 12, 4)).setTo(0.8);  // one bird, one peak (a plateau of two)
  maps.core(cv::Rect(25, 3, 2, 1)).setTo(0.9);
  maps.bird(cv::Rect(20, 12, 4, 4)).setTo(0.7);  // heat under the threshold
  maps.core(cv::Rect(21, 13, 1, 1)).setTo(0.2);
  LearnedModelInfo info;
  info.head = LearnedModelInfo::Head::kCentre;
  info.min_area = 3;
  auto masks = InstancesFromCentres(maps, info, camera_t(2), frame_t(5));
  ASSERT_EQ(masks.size(), 4u);
  EXPECT_EQ(masks[0].area(), 35);
  EXPECT_EQ(masks[1].area(), 15);
  EXPECT_EQ(masks[2].area(), 48);
  EXPECT_EQ(masks[3].area(), 16);
  EXPECT_NEAR(masks[3].score, 0.7, 1e-5);
  EXPECT_EQ(masks[0].source, InstanceMask::kCnn);
  EXPECT_EQ(masks[0].camera, camera_t(2));
  EXPECT_EQ(masks[0].frame, frame_t(5));
  // Without offsets each pixel joins the nearest peak.
  maps.offset_x.release();
  maps.offset_y.release();
  masks = InstancesFromCentres(maps, info, camera_t(2), frame_t(5));
  ASSERT_EQ(masks.size(), 4u);
  EXPECT_EQ(masks[0].area(), 25);
  EXPECT_EQ(masks[1].area(), 25);
  // A peak threshold above both peaks: the pair is one instance.
  info.core_threshold = 0.75;
  masks = InstancesFromCentres(maps, info, camera_t(2), frame_t(5));
  ASSERT_EQ(masks.size(), 3u);  // (4, 4) still seeds, (9, 4) at 0.7 does not
  EXPECT_EQ(masks[0].area(), 50);
  EXPECT_EQ(masks[1].area(), 48);
}

// A COCO file with one polygon and one uncompressed RLE annotation on a 12x8 image.
void WriteCoco(const fs::path& dir, const std::string& rle_counts) {
  cv::Mat image(8, 12, CV_8UC3, cv::Scalar(10, 20, 30));
  cv::imwrite((dir / "a.png").string(), image);
  WriteFileAtomically(dir / "coco.json", R"({
    "images": [{"id": 4, "file_name": "a.png", "width": 12, "height": 8}],
    "annotations": [
      {"id": 1, "image_id": 4, "category_id": 1, "iscrowd": 0,
       "segmentation": [[1, 1, 4, 1, 4, 3, 1, 3]]},
      {"id": 2, "image_id": 4, "category_id": 1, "iscrowd": 0,
       "segmentation": {"size": [8, 12], "counts": )" + rle_counts + R"(}}],
    "categories": [{"id": 1, "name": "bird"}]})");
}

TEST(Coco, PolygonsAndUncompressedRle) {
  testing::TempDir dir;
  // Column-major runs: 80 zeros (columns 0..9), then 3 ones (column 10, rows 0..2).
  WriteCoco(dir.path(), "[80, 3, 13]");
  const cv::Mat ids = CocoInstanceMap(dir / "coco.json", "a.png");
  ASSERT_EQ(ids.type(), CV_32S);
  // fillPoly covers the polygon's corners inclusively: columns 1..4, rows 1..3.
  EXPECT_EQ(cv::countNonZero(ids == 1), 12);
  EXPECT_EQ(ids.at<int>(1, 1), 1);
  EXPECT_EQ(ids.at<int>(3, 4), 1);
  EXPECT_EQ(cv::countNonZero(ids == 2), 3);
  EXPECT_EQ(ids.at<int>(0, 10), 2);
  EXPECT_EQ(ids.at<int>(2, 10), 2);
  EXPECT_EQ(ids.at<int>(3, 10), 0);
  const auto images = LoadCocoTrainingImages(dir / "coco.json", dir.path(), 1.0);
  ASSERT_EQ(images.size(), 1u);
  EXPECT_EQ(cv::countNonZero(images[0].bird), 15);
  EXPECT_EQ(images[0].bgr.at<cv::Vec3b>(0, 0), cv::Vec3b(10, 20, 30));
}

TEST(Coco, ErrorsNameTheFile) {
  testing::TempDir dir;
  WriteCoco(dir.path(), "\"compressed\"");
  EXPECT_THAT(ErrorOf([&] { LoadCocoTrainingImages(dir / "coco.json", dir.path(), 1.0); }),
              HasSubstr("compressed RLE"));
  WriteCoco(dir.path(), "[90, 30]");
  EXPECT_THAT(ErrorOf([&] { LoadCocoTrainingImages(dir / "coco.json", dir.path(), 1.0); }),
              HasSubstr("RLE counts run past the image"));
  WriteCoco(dir.path(), "[80, 3, 13]");
  fs::remove(dir / "a.png");
  EXPECT_THAT(ErrorOf([&] { LoadCocoTrainingImages(dir / "coco.json", dir.path(), 1.0); }),
              HasSubstr("cannot read image a.png"));
  WriteFileAtomically(dir / "bad.json", "{\"images\": [");
  EXPECT_THAT(ErrorOf([&] { LoadCocoTrainingImages(dir / "bad.json", dir.path(), 1.0); }),
              HasSubstr("bad.json: not valid JSON"));
}

}  // namespace
}  // namespace aviary
