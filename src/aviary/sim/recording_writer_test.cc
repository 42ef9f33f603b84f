#include "aviary/sim/recording_writer.h"

#include <fstream>
#include <iterator>

#include <gtest/gtest.h>
#include <opencv2/videoio.hpp>

#include "aviary/geometry/synthetic_rig.h"
#include "aviary/io/recording.h"
#include "aviary/util/error.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;

std::string Bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class RecordingWriterTest : public ::testing::Test {
 protected:
  RecordingWriterTest() {
    BoxRigOptions options;
    options.width = 96;
    options.height = 60;
    options.bottom_cameras = false;
    rig_ = MakeBoxRig(options);
    // Bird 0 flies along x at 6 m/s; bird 1 sits; bird 2 walks on the floor.
    for (int f = 0; f < kFrames; ++f) {
      FramePoses frame(3);
      frame[0].head = {2.0 + 0.15 * f, 1.2, 1.3};
      frame[0].tail = frame[0].head - Eigen::Vector3d(0.17, 0, 0.02);
      frame[0].state = BirdState::kFlying;
      frame[1].head = {3.0, 0.8, 2.08};
      frame[1].tail = {2.85, 0.8, 2.02};
      frame[2].head = {4.3 + 0.01 * f, 1.6, 0.07};
      frame[2].tail = frame[2].head - Eigen::Vector3d(0.15, 0.05, 0.06);
      frame[2].state = BirdState::kFloor;
      poses_.push_back(frame);
    }
  }
  static constexpr int kFrames = 6;
  Rig rig_;
  AviaryScene scene_ = MakeReferenceAviary();
  std::vector<BirdIdentity> flock_ = MakeFlock(3, 1, 2);
  std::vector<FramePoses> poses_;
};

TEST_F(RecordingWriterTest, WritesARecordingThatOpensAndMatchesTheRenderer) {
  testing::TempDir dir;
  RecordingWriteOptions write;
  write.threads = 2;
  RenderRecording(rig_, scene_, flock_, poses_, RenderOptions{}, write, 5, dir.path());
  const Recording recording = Recording::Open(dir / "recording");
  ASSERT_EQ(recording.cameras().size(), 4u);
  EXPECT_DOUBLE_EQ(recording.fps(), 40.0);
  EXPECT_EQ(recording.common_frame_count(), kFrames);
  EXPECT_TRUE(CheckRecordingAgainstRig(recording, rig_).empty());
  const Renderer renderer(rig_, scene_, flock_, RenderOptions{}, 5);
  for (const auto& camera : recording.cameras()) {
    EXPECT_EQ(camera.width, 96);
    EXPECT_EQ(camera.height, 60);
    ASSERT_EQ(camera.timestamps.size(), static_cast<std::size_t>(kFrames));
    EXPECT_DOUBLE_EQ(camera.timestamps[3], 3 / 40.0);
    // FFV1 is lossless and the instance file exact: both equal a direct render.
    const camera_t id = *rig_.Find(camera.name);
    cv::VideoCapture video(camera.video.string(), cv::CAP_FFMPEG);
    InstanceReader instances(dir / "truth" / "instances", camera.name);
    ASSERT_EQ(instances.frame_count(), kFrames);
    for (int f = 0; f < kFrames; ++f) {
      cv::Mat decoded, ids, image, expected_ids;
      ASSERT_TRUE(video.read(decoded));
      ASSERT_TRUE(instances.Read(&ids));
      renderer.Render(id, frame_t(f), f / 40.0, poses_[f], poses_[f == 0 ? 0 : f - 1], &image,
                      &expected_ids);
      EXPECT_EQ(cv::norm(decoded, image, cv::NORM_INF), 0) << camera.name << " frame " << f;
      EXPECT_EQ(cv::norm(ids, expected_ids, cv::NORM_INF), 0) << camera.name << " frame " << f;
    }
  }
  // Nothing else is left in the output directory (no staging directory).
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++entries;
  EXPECT_EQ(entries, 2);  // recording/, truth/
}

TEST_F(RecordingWriterTest, SameSeedGivesByteIdenticalFilesAtAnyThreadCount) {
  testing::TempDir a, b;
  RecordingWriteOptions one, many;
  one.threads = 1;
  many.threads = 3;
  RenderRecording(rig_, scene_, flock_, poses_, RenderOptions{}, one, 8, a.path());
  RenderRecording(rig_, scene_, flock_, poses_, RenderOptions{}, many, 8, b.path());
  for (const auto& camera : rig_.cameras()) {
    const std::string video = "recording/" + camera.name() + ".mkv";
    const std::string ids = "truth/instances/" + camera.name() + ".inst";
    EXPECT_EQ(Bytes(a / video), Bytes(b / video)) << video;
    EXPECT_EQ(Bytes(a / ids), Bytes(b / ids)) << ids;
    EXPECT_GT(Bytes(a / video).size(), 1000u);
  }
  EXPECT_EQ(Bytes(a / "recording/recording.toml"), Bytes(b / "recording/recording.toml"));
}

TEST_F(RecordingWriterTest, H264WritesMp4) {
  testing::TempDir dir;
  RecordingWriteOptions write;
  write.codec = VideoCodec::kH264;
  write.write_instances = false;
  try {
    RenderRecording(rig_, scene_, flock_, poses_, RenderOptions{}, write, 1, dir.path());
  } catch (const InputError& e) {
    // The one acceptable failure: a build without an H.264 encoder, said clearly.
    ASSERT_NE(std::string(e.what()).find("not available"), std::string::npos) << e.what();
    EXPECT_FALSE(fs::exists(dir / "recording"));
    GTEST_SKIP() << e.what();
  }
  const Recording recording = Recording::Open(dir / "recording");
  EXPECT_EQ(recording.cameras().front().video.extension(), ".mp4");
  EXPECT_EQ(recording.common_frame_count(), kFrames);
  EXPECT_FALSE(fs::exists(dir / "truth" / "instances"));
}

TEST_F(RecordingWriterTest, BadInputLeavesNothingBehind) {
  testing::TempDir dir;
  const fs::path out = dir / "out";
  auto expect_error = [&](const std::vector<FramePoses>& poses, const fs::path& where,
                          const std::string& message) {
    try {
      RenderRecording(rig_, scene_, flock_, poses, RenderOptions{}, {}, 1, where);
      ADD_FAILURE() << "no error for: " << message;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  };
  auto wrong_count = poses_;
  wrong_count[4].pop_back();
  expect_error(wrong_count, out, "frame 4: poses has 2 birds, but the flock has 3");
  auto nan = poses_;
  nan[2][1].tail.z() = std::numeric_limits<double>::quiet_NaN();
  expect_error(nan, out, "not finite");
  EXPECT_FALSE(fs::exists(out / "recording"));
  EXPECT_FALSE(fs::exists(out / "truth"));
  std::ofstream(dir / "blocker") << "a file, not a directory";
  expect_error(poses_, dir / "blocker" / "out", "cannot create directory");
  // A rerun replaces a previous output only once the new one is complete.
  RecordingWriteOptions write;
  RenderRecording(rig_, scene_, flock_, poses_, RenderOptions{}, write, 1, out);
  const std::string before = Bytes(out / "recording/cam0.mkv");
  expect_error(nan, out, "not finite");
  EXPECT_EQ(Bytes(out / "recording/cam0.mkv"), before);
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(out)) ++entries;
  EXPECT_EQ(entries, 2);
}

}  // namespace
}  // namespace aviary
