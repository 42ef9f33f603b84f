#include "aviary/io/recording.h"

#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/videoio.hpp>

#include "aviary/geometry/synthetic_rig.h"
#include "aviary/util/error.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

void WriteVideo(const fs::path& path, int width, int height, int frames) {
  cv::VideoWriter writer(path.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('F', 'F', 'V', '1'),
                         40.0, cv::Size(width, height), true);
  ASSERT_TRUE(writer.isOpened()) << path;
  for (int i = 0; i < frames; ++i) {
    cv::Mat frame(height, width, CV_8UC3, cv::Scalar(10 * i, 50, 200));
    writer.write(frame);
  }
}

void WriteText(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

using testing::ErrorOf;

TEST(Recording, FindsVideosByNameAndProbesThem) {
  testing::TempDir dir;
  WriteVideo(dir / "cam0.mkv", 64, 48, 5);
  WriteVideo(dir / "cam1.mkv", 64, 48, 6);
  WriteText(dir / "cam0_ts.txt", "0 0.0\n1 0.025\n# comment\n2 0.05\n3 0.075\n4 0.1\n");
  const Recording recording = Recording::Open(dir.path());
  ASSERT_EQ(recording.cameras().size(), 2u);
  const RecordingCamera& cam0 = recording.cameras()[0];
  EXPECT_EQ(cam0.name, "cam0");
  EXPECT_EQ(cam0.width, 64);
  EXPECT_EQ(cam0.height, 48);
  EXPECT_EQ(cam0.frame_count, 5);
  EXPECT_NEAR(cam0.fps, 40.0, 1e-6);
  ASSERT_EQ(cam0.timestamps.size(), 5u);
  EXPECT_DOUBLE_EQ(cam0.timestamps[4], 0.1);
  EXPECT_FALSE(recording.cameras()[1].timestamps_file.has_value());
  EXPECT_EQ(recording.common_frame_count(), 5);
}

TEST(Recording, ReadsAManifest) {
  testing::TempDir dir;
  fs::create_directory(dir / "videos");
  WriteVideo(dir / "videos" / "left.avi", 32, 24, 3);
  WriteText(dir / "recording.toml",
            "format_version = 1\nfps = 40.0\ncalibration = \"calib.toml\"\n"
            "[[camera]]\nname = \"cam0\"\nvideo = \"videos/left.avi\"\n");
  const Recording recording = Recording::Open(dir.path());
  ASSERT_EQ(recording.cameras().size(), 1u);
  EXPECT_EQ(recording.cameras()[0].name, "cam0");
  EXPECT_EQ(recording.cameras()[0].frame_count, 3);
  EXPECT_DOUBLE_EQ(recording.fps(), 40.0);
  ASSERT_TRUE(recording.calibration().has_value());
  EXPECT_EQ(recording.calibration()->filename(), "calib.toml");
}

TEST(Recording, BadRecordingsAreNamed) {
  testing::TempDir dir;
  EXPECT_THAT(ErrorOf([&] { Recording::Open(dir / "nope"); }), HasSubstr("does not exist"));
  EXPECT_THAT(ErrorOf([&] { Recording::Open(dir.path()); }), HasSubstr("no videos"));

  WriteText(dir / "cam0.mkv", "this is not a video");
  EXPECT_THAT(ErrorOf([&] { Recording::Open(dir.path()); }),
              HasSubstr("cannot open the video of camera 'cam0'"));

  WriteVideo(dir / "cam0.mkv", 32, 24, 3);
  WriteText(dir / "cam0_ts.txt", "0 0.0\n1 0.025\n");
  EXPECT_THAT(ErrorOf([&] { Recording::Open(dir.path()); }),
              HasSubstr("2 timestamps for camera 'cam0', but its video"));
  WriteText(dir / "cam0_ts.txt", "0 0.0\n1 0.025\n2 0.02\n");
  EXPECT_THAT(ErrorOf([&] { Recording::Open(dir.path()); }),
              HasSubstr("cam0_ts.txt:3: time 0.02 is not after"));
  WriteText(dir / "cam0_ts.txt", "0 0.0\n1 nan\n2 0.05\n");
  EXPECT_THAT(ErrorOf([&] { Recording::Open(dir.path()); }), HasSubstr("not a finite number"));
  WriteText(dir / "cam0_ts.txt", "0 0.0\n2 0.05\n3 0.075\n");
  EXPECT_THAT(ErrorOf([&] { Recording::Open(dir.path()); }), HasSubstr("expected frame 1, got 2"));
  fs::remove(dir / "cam0_ts.txt");

  WriteText(dir / "recording.toml", "format_version = 2\n");
  EXPECT_THAT(ErrorOf([&] { Recording::Open(dir.path()); }), HasSubstr("format_version 2"));
  WriteText(dir / "recording.toml", "format_version = 1\n[[camera]]\nname = \"cam0\"\n");
  EXPECT_THAT(ErrorOf([&] { Recording::Open(dir.path()); }),
              HasSubstr("[[camera]] #0: missing key 'video'"));
  WriteText(dir / "recording.toml", "format_version = 1\n[[camera]\n");
  EXPECT_THAT(ErrorOf([&] { Recording::Open(dir.path()); }), HasSubstr("recording.toml:2"));
}

TEST(Recording, FrameSizeIsCheckedAgainstTheCalibration) {
  testing::TempDir dir;
  BoxRigOptions options;
  options.width = 64;
  options.height = 40;
  options.bottom_cameras = false;
  const Rig rig = MakeBoxRig(options);
  for (int i = 0; i < 4; ++i) WriteVideo(dir / fmt::format("cam{}.mkv", i), 64, 40, 2);
  EXPECT_TRUE(CheckRecordingAgainstRig(Recording::Open(dir.path()), rig).empty());

  // Width a few pixels off: a warning. Height off: an error naming the camera and sizes.
  WriteVideo(dir / "cam2.mkv", 60, 40, 2);
  const auto warnings = CheckRecordingAgainstRig(Recording::Open(dir.path()), rig);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_THAT(warnings[0], HasSubstr("camera 'cam2'"));
  WriteVideo(dir / "cam2.mkv", 64, 48, 2);
  EXPECT_THAT(ErrorOf([&] { CheckRecordingAgainstRig(Recording::Open(dir.path()), rig); }),
              HasSubstr("camera 'cam2': the calibration says 64x40 but the video"));
  fs::remove(dir / "cam2.mkv");
  EXPECT_THAT(ErrorOf([&] { CheckRecordingAgainstRig(Recording::Open(dir.path()), rig); }),
              HasSubstr("no video for camera 'cam2'"));
}

}  // namespace
}  // namespace aviary
