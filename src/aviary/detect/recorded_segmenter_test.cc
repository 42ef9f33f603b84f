#include "aviary/detect/recorded_segmenter.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "aviary/util/testing.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::ErrorOf;

InstanceMask Mask(int view, long frame, InstanceMask::Source source, float score, int row) {
  InstanceMask mask;
  mask.camera = camera_t(view);
  mask.frame = frame_t(frame);
  mask.source = source;
  mask.score = score;
  mask.runs = {{row, 2, 6}, {row + 1, 3, 5}};
  return mask;
}

// Two views, frames 5 and 7 (6 has no line: a file for other frames than asked).
struct Recorded : ::testing::Test {
  void SetUp() override {
    DetectionsWriter writer(path, cameras);
    writer.Write({frame_t(5),
                  {{Mask(0, 5, InstanceMask::kCnn, 0.9f, 1), Mask(0, 5, InstanceMask::kMotion, 1, 8),
                    Mask(0, 5, InstanceMask::kCnn, 0.4f, 12)},
                   {Mask(1, 5, InstanceMask::kCnn, 0.95f, 3)}}});
    writer.Write({frame_t(7), {{}, {Mask(1, 7, InstanceMask::kCnn, 0.8f, 20)}}});
    writer.Commit();
  }
  testing::TempDir dir;
  fs::path path = dir / "cnn.rle";
  std::vector<DetectionCamera> cameras{{"a", 40, 30}, {"b", 40, 30}};
  cv::Mat image;  // unused by the replay
};

TEST_F(Recorded, ReplaysTheCnnMasksOfEachFrameAndView) {
  const SegmenterFactory factory = RecordedSegmenters(path, cameras, 0.5);
  auto view0 = factory(), view1 = factory();
  EXPECT_EQ(view0->Describe(), "recorded masks " + path.string());
  // View 0, frame 5: the CNN mask scored 0.9; the motion mask and the one under 0.5 are not.
  const auto a = view0->Segment(image, camera_t(0), frame_t(5));
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0], Mask(0, 5, InstanceMask::kCnn, 0.9f, 1));
  const auto b = view1->Segment(image, camera_t(1), frame_t(5));
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].runs[0].row, 3);
  // Frame 7: both views read the shared reader's frame.
  EXPECT_TRUE(view0->Segment(image, camera_t(0), frame_t(7)).empty());
  ASSERT_EQ(view1->Segment(image, camera_t(1), frame_t(7)).size(), 1u);
  EXPECT_THAT(ErrorOf([&] { view0->Segment(image, camera_t(0), frame_t(8)); }),
              HasSubstr("cnn.rle: no frame 8 (the file ends at frame 7)"));
}

TEST_F(Recorded, AFrameTheFileDoesNotHoldIsAnError) {
  auto segmenter = RecordedSegmenters(path, cameras)();
  EXPECT_THAT(ErrorOf([&] { segmenter->Segment(image, camera_t(0), frame_t(4)); }),
              HasSubstr("no frame 4 (its next frame is 5"));
  segmenter = RecordedSegmenters(path, cameras)();
  EXPECT_EQ(segmenter->Segment(image, camera_t(0), frame_t(5)).size(), 2u);  // min_score 0
  EXPECT_THAT(ErrorOf([&] { segmenter->Segment(image, camera_t(0), frame_t(6)); }),
              HasSubstr("no frame 6 (its next frame is 7"));
}

TEST_F(Recorded, OtherCamerasAreAnError) {
  EXPECT_THAT(ErrorOf([&] { RecordedSegmenters(path, {{"a", 40, 30}, {"b", 80, 30}}); }),
              HasSubstr("its cameras (a 40x30 b 40x30) are not the recording's (a 40x30 b 80x30)"));
  EXPECT_THAT(ErrorOf([&] { RecordedSegmenters(path, {{"a", 40, 30}}); }),
              HasSubstr("are not the recording's (a 40x30)"));
  EXPECT_THAT(ErrorOf([&] { RecordedSegmenters(dir / "missing.rle", cameras); }),
              HasSubstr("missing.rle"));
}

}  // namespace
}  // namespace aviary
