#include "aviary/detect/masks.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

InstanceMask RandomMask(std::mt19937& rng, int view, long frame, int width, int height) {
  InstanceMask mask;
  mask.camera = camera_t(view);
  mask.frame = frame_t(frame);
  mask.source = static_cast<InstanceMask::Source>(rng() % 4);  // motion, cnn, shadow, held
  mask.score = std::uniform_real_distribution<float>(0, 1)(rng);
  mask.step = 1 + static_cast<int>(rng() % 3);
  const int rows = 1 + static_cast<int>(rng() % 5);
  int row = static_cast<int>(rng() % (height - rows));
  for (int i = 0; i < rows; ++i, ++row) {
    int col = static_cast<int>(rng() % 10);
    while (col < width - 3 && rng() % 3 != 0) {
      const int end = col + 1 + static_cast<int>(rng() % 3);
      mask.runs.push_back({row, col, end});
      col = end + 1 + static_cast<int>(rng() % 4);
    }
    if (mask.runs.empty() || mask.runs.back().row != row) mask.runs.push_back({row, 0, width});
  }
  return mask;
}

std::vector<DetectionCamera> Cameras() { return {{"cam0", 64, 40}, {"side", 32, 20}}; }

TEST(Masks, AreaAndBoundingBox) {
  InstanceMask mask;
  mask.runs = {{3, 5, 9}, {4, 2, 6}, {6, 7, 8}};
  EXPECT_EQ(mask.area(), 4 + 4 + 1);
  EXPECT_EQ(mask.bbox(), cv::Rect(2, 3, 7, 4));  // columns 2..8, rows 3..6
  EXPECT_EQ(InstanceMask().bbox(), cv::Rect());
}

// A mask of every pixel (row, col) of a width x height grid for which `inside` holds, kept on
// the grid of spacing `step` as a subsampled mask is.
template <typename Inside>
InstanceMask MaskWhere(int width, int height, int step, Inside inside) {
  InstanceMask mask;
  mask.step = step;
  for (int r = 0; r < height; r += step) {
    for (int c = 0; c < width; c += step) {
      if (!inside(r, c)) continue;
      if (step == 1 && !mask.runs.empty() && mask.runs.back().row == r &&
          mask.runs.back().col_end == c) {
        ++mask.runs.back().col_end;
      } else {
        mask.runs.push_back({r, c, c + 1});
      }
    }
  }
  return mask;
}

TEST(Masks, ElongationOfDiscsRectanglesAndLines) {
  EXPECT_DOUBLE_EQ(MaskElongation(InstanceMask()), 1);
  // A filled w x h rectangle: exactly w / h (pixels as uniform squares), wherever it is.
  const auto rect = [](int x0, int y0, int w, int h) {
    return [=](int r, int c) { return c >= x0 && c < x0 + w && r >= y0 && r < y0 + h; };
  };
  EXPECT_NEAR(MaskElongation(MaskWhere(200, 100, 1, rect(10, 20, 30, 10))), 3.0, 1e-9);
  EXPECT_NEAR(MaskElongation(MaskWhere(200, 100, 1, rect(150, 7, 8, 40))), 5.0, 1e-9);
  EXPECT_NEAR(MaskElongation(MaskWhere(200, 100, 1, rect(3, 3, 1, 1))), 1.0, 1e-9);
  // A one-pixel row of 12: its variance along the row is (144 - 1) / 12 + 1 / 12 = 12.
  EXPECT_NEAR(MaskElongation(MaskWhere(200, 100, 1, rect(5, 5, 12, 1))), 12.0, 1e-9);
  // A disc is 1 to within its pixelisation; a tilted bar (a perch) is as elongated as upright.
  const auto disc = [](int r, int c) { return (r - 50) * (r - 50) + (c - 60) * (c - 60) <= 400; };
  EXPECT_NEAR(MaskElongation(MaskWhere(200, 100, 1, disc)), 1.0, 0.01);
  const auto bar = [](int r, int c) {  // 6 wide, ~100 long, along the diagonal
    const double along = (r + c) / std::sqrt(2.0), across = (c - r) / std::sqrt(2.0);
    return std::abs(across) < 3 && along > 30 && along < 130;
  };
  const double tilted = MaskElongation(MaskWhere(200, 100, 1, bar));
  EXPECT_NEAR(tilted, 100.0 / 6.0, 1.5);
  // A subsampled mask (each kept pixel a step x step block) gives the dense mask's figure.
  EXPECT_NEAR(MaskElongation(MaskWhere(200, 100, 2, rect(10, 20, 30, 10))), 3.0, 1e-9);
  EXPECT_NEAR(MaskElongation(MaskWhere(200, 100, 3, disc)), 1.0, 0.05);
}

// A bird's motion mask with the part MOG2 labelled shadow beside it (a 1-pixel seam, as the
// detector's opening of the shadow pixels can leave), a second motion mask that a second shadow
// (a band under both) bridges to the first, a lone shadow, and a CNN mask touching the first: the two shadows
// and the second motion mask join the first, on the coarsest member's grid; the lone shadow
// and the CNN mask stay as they are.
TEST(Masks, JoinShadowMasksMergesShadowsIntoTheMotionMasksTheyTouch) {
  const auto rect = [](int x0, int y0, int w, int h) {
    return [=](int r, int c) { return c >= x0 && c < x0 + w && r >= y0 && r < y0 + h; };
  };
  const auto with = [](InstanceMask m, InstanceMask::Source source) {
    m.source = source;
    return m;
  };
  const InstanceMask bird = with(MaskWhere(200, 100, 1, rect(10, 10, 20, 20)), InstanceMask::kMotion);
  const InstanceMask beside = with(MaskWhere(200, 100, 1, rect(31, 10, 10, 20)), InstanceMask::kShadow);
  const InstanceMask other = with(MaskWhere(200, 100, 2, rect(60, 10, 20, 20)), InstanceMask::kMotion);
  const InstanceMask bridge = with(MaskWhere(200, 100, 1, rect(20, 31, 50, 3)), InstanceMask::kShadow);
  const InstanceMask lone = with(MaskWhere(200, 100, 1, rect(150, 60, 10, 10)), InstanceMask::kShadow);
  const InstanceMask cnn = with(MaskWhere(200, 100, 1, rect(0, 10, 9, 20)), InstanceMask::kCnn);
  std::vector<InstanceMask> masks = {cnn, bird, beside, lone, other, bridge};
  EXPECT_EQ(JoinShadowMasks(&masks, 2), 2);
  ASSERT_EQ(masks.size(), 3u);
  EXPECT_EQ(masks[0], cnn);
  EXPECT_EQ(masks[2], lone);
  const InstanceMask& joined = masks[1];
  EXPECT_EQ(joined.source, InstanceMask::kMotion);
  EXPECT_EQ(joined.step, 2);  // the coarsest member's grid
  // Every member's grid points, on the grid of 2: what MaskWhere gives at step 2.
  const InstanceMask expected = MaskWhere(200, 100, 2, [&](int r, int c) {
    return rect(10, 10, 20, 20)(r, c) || rect(31, 10, 10, 20)(r, c) ||
           rect(60, 10, 20, 20)(r, c) || rect(20, 31, 50, 3)(r, c);
  });
  std::set<std::pair<int, int>> got, want;
  for (const auto& run : joined.runs) {
    for (int c = run.col_begin; c < run.col_end; ++c) got.insert({run.row, c});
  }
  for (const auto& run : expected.runs) {
    for (int c = run.col_begin; c < run.col_end; ++c) want.insert({run.row, c});
  }
  EXPECT_EQ(got, want);
  for (std::size_t i = 1; i < joined.runs.size(); ++i) {  // sorted, not overlapping
    const auto& a = joined.runs[i - 1];
    const auto& b = joined.runs[i];
    EXPECT_TRUE(a.row < b.row || (a.row == b.row && a.col_end <= b.col_begin));
  }
  // A gap wider than allowed joins nothing; without shadows, or without motion, nothing moves.
  std::vector<InstanceMask> far = {bird, beside};
  EXPECT_EQ(JoinShadowMasks(&far, 1), 0);
  EXPECT_EQ(far.size(), 2u);
  std::vector<InstanceMask> step1 = {bird, beside};
  EXPECT_EQ(JoinShadowMasks(&step1, 2), 1);
  ASSERT_EQ(step1.size(), 1u);
  EXPECT_EQ(step1[0].step, 1);
  EXPECT_EQ(step1[0].area(), 400 + 200);
  EXPECT_EQ(step1[0].runs.size(), 40u);  // per row, the bird's run and the shadow's (the seam)
  std::vector<InstanceMask> shadows_only = {beside, lone};
  EXPECT_EQ(JoinShadowMasks(&shadows_only, 2), 0);
  EXPECT_EQ(shadows_only[0], beside);
}

TEST(Masks, FileRoundTripIsExact) {
  testing::TempDir dir;
  std::mt19937 rng(7);
  const auto cameras = Cameras();
  std::vector<DetectionFrame> written;
  DetectionsWriter writer(dir / "d.rle", cameras);
  for (long f : {0L, 1L, 5L, 6L}) {
    DetectionFrame frame{frame_t(f), {{}, {}}};
    for (int v = 0; v < 2; ++v) {
      const int n = static_cast<int>(rng() % 4);  // views without masks too
      for (int i = 0; i < n; ++i) {
        frame.views[v].push_back(
            RandomMask(rng, v, f, cameras[v].width, cameras[v].height));
      }
    }
    writer.Write(frame);
    written.push_back(frame);
  }
  EXPECT_FALSE(fs::exists(dir / "d.rle"));  // nothing under the final name before Commit
  writer.Commit();
  std::vector<DetectionCamera> read_cameras;
  const auto read = ReadDetections(dir / "d.rle", &read_cameras);
  EXPECT_EQ(read_cameras, cameras);
  ASSERT_EQ(read.size(), written.size());
  for (std::size_t i = 0; i < read.size(); ++i) {
    EXPECT_EQ(read[i].frame, written[i].frame);
    EXPECT_EQ(read[i].views, written[i].views) << "frame " << written[i].frame;
  }
}

// Writes a valid two-frame file and returns its text.
std::string ValidFile(const testing::TempDir& dir) {
  DetectionsWriter writer(dir / "ok.rle", Cameras());
  InstanceMask mask;
  mask.camera = camera_t(1);
  mask.frame = frame_t(3);
  mask.runs = {{2, 3, 5}};
  writer.Write({frame_t(2), {{}, {}}});
  writer.Write({frame_t(3), {{}, {mask}}});
  writer.Commit();
  return ReadTextFile(dir / "ok.rle");
}

std::string ReadError(const testing::TempDir& dir, const std::string& text) {
  WriteFileAtomically(dir / "bad.rle", text);
  try {
    ReadDetections(dir / "bad.rle");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Masks, CorruptOrTruncatedFilesNameTheFileLineAndFrame) {
  testing::TempDir dir;
  const std::string valid = ValidFile(dir);
  ASSERT_THAT(valid, HasSubstr("frame 3\nmask 1 motion 1 1 1 2 3 5\nend 2\n"));
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string text = valid;
    text.replace(text.find(from), from.size(), to);
    return text;
  };
  EXPECT_THAT(ReadError(dir, valid.substr(0, valid.find("end"))),
              HasSubstr("frame 3: truncated"));
  EXPECT_THAT(ReadError(dir, valid.substr(0, valid.find("2 3 5"))),
              HasSubstr("bad.rle:7: frame 3: run count '1'"));
  EXPECT_THAT(ReadError(dir, replaced("2 3 5", "2 3 40")),
              HasSubstr("bad.rle:7: frame 3: run 1 (row 2, columns 3..40) is empty or outside "
                        "side's 32x20 image"));
  EXPECT_THAT(ReadError(dir, replaced("motion", "magic")), HasSubstr("unknown mask source"));
  EXPECT_THAT(ReadError(dir, replaced("frame 3", "frame 1")),
              HasSubstr("frame 1: frames must be strictly increasing"));
  EXPECT_THAT(ReadError(dir, replaced("end 2", "end 3")),
              HasSubstr("the trailer says 3 frames, the file holds 2"));
  EXPECT_THAT(ReadError(dir, replaced("aviary-detections 1", "aviary-detections 2")),
              HasSubstr("bad.rle:1: format_version 2 is not 1"));
  EXPECT_THAT(ReadError(dir, "P6 binary image"), HasSubstr("not a detections file"));
  EXPECT_THAT(ReadError(dir, replaced("mask 1", "mask 2")), HasSubstr("VIEW in 0..1"));
  EXPECT_THAT(ReadError(dir, ""), HasSubstr("empty file"));
  try {
    ReadDetections(dir / "missing.rle");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("missing.rle: cannot open"));
  }
}

}  // namespace
}  // namespace aviary
