#include "aviary/wild/show.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/videoio.hpp>

#include "aviary/util/error.h"
#include "aviary/util/testing.h"
#include "aviary/wild/test_dataset.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using testing::ErrorOf;

// Canvas pixel of world point `point` in view `k` of the tiny dataset's 2x2 grid at
// scale 1 (cells 64x40 below the banner).
cv::Point CanvasPixel(const Camera& camera, int k, const Eigen::Vector3d& point) {
  const Eigen::Vector2d pixel = *camera.Project(point);
  return cv::Point((k % 2) * 64 + static_cast<int>(std::lround(pixel.x())),
                   kWildShowBannerHeight + (k / 2) * 40 + static_cast<int>(std::lround(pixel.y())));
}

// H.264 / MPEG-4 are lossy: a marker pixel must be clearly its colour, tolerance 60 levels.
void ExpectColour(const cv::Mat& image, cv::Point at, cv::Vec3b want, const std::string& what) {
  ASSERT_TRUE(at.x >= 0 && at.y >= 0 && at.x < image.cols && at.y < image.rows) << what;
  const cv::Vec3b got = image.at<cv::Vec3b>(at);
  for (int ch = 0; ch < 3; ++ch) {
    EXPECT_NEAR(got[ch], want[ch], 60) << what << " channel " << ch << " at " << at;
  }
}

TEST(WildShow, WritesTheGridWithStartAndEndPointsMarked) {
  testing::TempDir dir;
  const auto sequences = testing::WriteTinyWildDataset(dir / "data");
  const WildDataset dataset = WildDataset::Open(dir / "data");
  WildShowOptions options;
  options.sequence_index = 0;  // seq 2, frames 10..19
  options.preroll = 2;
  options.scale = 1.0;
  options.out = dir / "seq.mp4";
  const WildShowResult result = ShowWildSequence(dataset, options);
  EXPECT_EQ(result.frames, 12);
  EXPECT_EQ(result.preroll, 2);
  EXPECT_EQ(result.width, 128);
  EXPECT_EQ(result.height, 80 + kWildShowBannerHeight);
  ASSERT_FALSE(result.views_seeing_start.empty());
  ASSERT_FALSE(result.views_seeing_end.empty());
  // Only the finished video is left in the directory.
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir.path())) names.push_back(e.path().filename());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"data", "seq.mp4"}));

  cv::VideoCapture video((dir / "seq.mp4").string(), cv::CAP_FFMPEG);
  ASSERT_TRUE(video.isOpened());
  EXPECT_EQ(video.get(cv::CAP_PROP_FRAME_COUNT), 12);
  EXPECT_EQ(video.get(cv::CAP_PROP_FRAME_WIDTH), 128);
  EXPECT_EQ(video.get(cv::CAP_PROP_FRAME_HEIGHT), 104);
  cv::Mat first;
  ASSERT_TRUE(video.read(first));
  const Rig& rig = dataset.rig();
  const WildSequence& s = sequences[1];
  const auto start_k = *rig.Find(result.views_seeing_start.front());
  const auto end_k = *rig.Find(result.views_seeing_end.front());
  EXPECT_EQ(rig.CamerasSeeing(s.start_head).front(), start_k);
  ExpectColour(first, CanvasPixel(rig.camera(start_k), start_k.value(), s.start_head),
               cv::Vec3b(0, 255, 0), "start point");
  ExpectColour(first, CanvasPixel(rig.camera(end_k), end_k.value(), s.end_head),
               cv::Vec3b(0, 0, 255), "end point");
  // The background there is the coded video's (green 20 k + 10, red 120): the marker did it.
  EXPECT_LT(testing::CodedColour(start_k.value(), 8)[1], 100);
  EXPECT_TRUE(result.codec == "avc1" || result.codec == "mp4v") << result.codec;
  int frames = 1;
  cv::Mat image;
  while (video.read(image)) ++frames;
  EXPECT_EQ(frames, 12);
}

TEST(WildShow, BadOptionsAndMissingRecordingWriteNothing) {
  testing::TempDir dir;
  testing::WriteTinyWildDataset(dir / "data", /*with_recording=*/false);
  const WildDataset dataset = WildDataset::Open(dir / "data");
  WildShowOptions options;
  options.out = dir / "seq.mp4";
  EXPECT_THAT(ErrorOf([&] { ShowWildSequence(dataset, options); }), HasSubstr("no recording"));
  options.scale = 0;
  EXPECT_THAT(ErrorOf([&] { ShowWildSequence(dataset, options); }), HasSubstr("--scale"));
  options.scale = 0.5;
  options.sequence_index = 5;
  EXPECT_THAT(ErrorOf([&] { ShowWildSequence(dataset, options); }), HasSubstr("out of range"));
  options.sequence_index = 0;
  options.out = dir / "nope" / "seq.mp4";
  EXPECT_THAT(ErrorOf([&] { ShowWildSequence(dataset, options); }), HasSubstr("does not exist"));
  EXPECT_FALSE(fs::exists(dir / "seq.mp4"));
}

TEST(WildShow, PixelCentresMapToPixelCentres) {
  EXPECT_TRUE(ScalePixel({0, 0}, 0.5).isApprox(Eigen::Vector2d(-0.25, -0.25)));
  EXPECT_TRUE(ScalePixel({1.5, 1.5}, 0.5).isApprox(Eigen::Vector2d(0.5, 0.5)));
  EXPECT_TRUE(ScalePixel({3, 7}, 1.0).isApprox(Eigen::Vector2d(3, 7)));
}

}  // namespace
}  // namespace aviary
