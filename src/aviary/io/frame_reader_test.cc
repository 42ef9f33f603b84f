#include "aviary/io/frame_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <opencv2/videoio.hpp>

#include "aviary/util/error.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr int kWidth = 48, kHeight = 32;

// Frame f of camera c is uniform BGR (8 f, 20 c + 10, 250 - 8 f): the blue channel says
// which frame came back, the green one which camera.
cv::Scalar Code(int camera, int frame) {
  return cv::Scalar(8 * frame, 20 * camera + 10, 250 - 8 * frame);
}

void WriteCodedVideo(const fs::path& path, int fourcc, int camera, int frames) {
  cv::VideoWriter writer(path.string(), cv::CAP_FFMPEG, fourcc, 40.0, cv::Size(kWidth, kHeight),
                         true);
  ASSERT_TRUE(writer.isOpened()) << path;
  for (int f = 0; f < frames; ++f) writer.write(cv::Mat(kHeight, kWidth, CV_8UC3, Code(camera, f)));
}

void WriteTimestamps(const fs::path& path, int frames, double offset_from, double offset) {
  std::ofstream out(path);
  for (int f = 0; f < frames; ++f)
    out << f << " " << f * 0.025 + (f >= offset_from ? offset : 0) << "\n";
}

const int kFfv1 = cv::VideoWriter::fourcc('F', 'F', 'V', '1');

// Checks that `frames` hold frame `frame` of cameras `cameras`, within `tolerance` levels.
void ExpectFrame(const std::vector<cv::Mat>& frames, const std::vector<int>& cameras, int frame,
                 double tolerance) {
  ASSERT_EQ(frames.size(), cameras.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    ASSERT_EQ(frames[i].type(), CV_8UC3);
    ASSERT_EQ(frames[i].size(), cv::Size(kWidth, kHeight));
    const cv::Scalar mean = cv::mean(frames[i]), want = Code(cameras[i], frame);
    for (int ch = 0; ch < 3; ++ch) {
      EXPECT_NEAR(mean[ch], want[ch], tolerance)
          << "view " << i << " (camera " << cameras[i] << ") frame " << frame << " channel " << ch;
    }
  }
}

TEST(MultiViewReader, ReadsEveryCameraFrameByFrame) {
  testing::TempDir dir;
  for (int c = 0; c < 3; ++c)
    WriteCodedVideo(dir / fmt::format("cam{}.mkv", c), kFfv1, c, c == 2 ? 32 : 30);
  MultiViewReader reader(Recording::Open(dir.path()));
  EXPECT_EQ(reader.camera_count(), 3u);
  EXPECT_EQ(reader.frame_count(), 30);  // the shortest video's
  std::vector<cv::Mat> frames;
  frame_t frame;
  for (int f = 0; f < 30; ++f) {
    ASSERT_TRUE(reader.Read(frames, &frame));
    EXPECT_EQ(frame.value(), f);
    ExpectFrame(frames, {0, 1, 2}, f, 0.0);  // FFV1 is lossless
  }
  EXPECT_FALSE(reader.Read(frames, &frame));
}

TEST(MultiViewReader, SeeksExactlyInIntraOnlyVideos) {
  testing::TempDir dir;
  for (int c = 0; c < 3; ++c) WriteCodedVideo(dir / fmt::format("cam{}.mkv", c), kFfv1, c, 30);
  // A subset of the cameras, in the order asked for.
  MultiViewReader reader(Recording::Open(dir.path()), {"cam2", "cam0"});
  std::vector<cv::Mat> frames;
  frame_t frame;
  for (int target : {17, 3, 29, 0, 12, 14, 13}) {
    reader.Seek(frame_t(target));
    EXPECT_EQ(reader.next_frame().value(), target);
    ASSERT_TRUE(reader.Read(frames, &frame));
    EXPECT_EQ(frame.value(), target);
    ExpectFrame(frames, {2, 0}, target, 0.0);
  }
  reader.Seek(frame_t(30));  // the end
  EXPECT_FALSE(reader.Read(frames));
  EXPECT_THROW(reader.Seek(frame_t(31)), InputError);
  EXPECT_THROW(reader.Seek(frame_t(-1)), InputError);
  EXPECT_THROW(MultiViewReader(Recording::Open(dir.path()), {"cam9"}), InputError);
}

// Index of the frame whose code is nearest to `image`'s mean colour (lossy videos).
int NearestFrame(const cv::Mat& image, int camera, int frames) {
  const cv::Scalar mean = cv::mean(image);
  int best = -1;
  double best_distance = INFINITY;
  for (int f = 0; f < frames; ++f) {
    const double d = cv::norm(mean - Code(camera, f));
    if (d < best_distance) best = f, best_distance = d;
  }
  return best;
}

// MPEG-4 part 2 has predicted frames: the reader decodes forward rather than trusting the
// container's seek. Lossy (a few levels off), so each view must be nearest to its frame's
// code, which differs from the neighbouring frames' by 8 levels in two channels.
TEST(MultiViewReader, SeeksInInterFrameVideosByDecodingForward) {
  testing::TempDir dir;
  const int mp4v = cv::VideoWriter::fourcc('m', 'p', '4', 'v');
  for (int c = 0; c < 2; ++c) WriteCodedVideo(dir / fmt::format("cam{}.mp4", c), mp4v, c, 30);
  MultiViewReader reader(Recording::Open(dir.path()));
  std::vector<cv::Mat> frames;
  for (int target : {20, 5, 25, 26, 1}) {
    reader.Seek(frame_t(target));
    ASSERT_TRUE(reader.Read(frames));
    ASSERT_EQ(frames.size(), 2u);
    EXPECT_EQ(NearestFrame(frames[0], 0, 30), target);
    EXPECT_EQ(NearestFrame(frames[1], 1, 30), target);
  }
}

TEST(MultiViewReader, TimestampsThatDisagreeNameTheCameraAndFrame) {
  testing::TempDir dir;
  for (int c = 0; c < 3; ++c) {
    WriteCodedVideo(dir / fmt::format("cam{}.mkv", c), kFfv1, c, 20);
    WriteTimestamps(dir / fmt::format("cam{}_ts.txt", c), 20, 0, 0.0);
  }
  // 10 ms off at 40 Hz (period 25 ms) is within half a period: accepted.
  WriteTimestamps(dir / "cam1_ts.txt", 20, 12, 0.010);
  EXPECT_NO_THROW(MultiViewReader{Recording::Open(dir.path())});
  // 20 ms off from frame 12 on is not.
  WriteTimestamps(dir / "cam1_ts.txt", 20, 12, 0.020);
  try {
    MultiViewReader reader(Recording::Open(dir.path()));
    ADD_FAILURE() << "cam1 is out of step from frame 12";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("camera 'cam1' frame 12 has time 0.32 s"));
    EXPECT_THAT(e.what(), HasSubstr("cam1_ts.txt"));
    EXPECT_THROW(CheckTimestampsAgree(Recording::Open(dir.path())), InputError);
  }
  // Without cam1 in the selection the others agree.
  EXPECT_NO_THROW(MultiViewReader(Recording::Open(dir.path()), {"cam0", "cam2"}));
  // One camera without timestamps: nothing to compare, taken on trust.
  fs::remove(dir / "cam2_ts.txt");
  EXPECT_NO_THROW(MultiViewReader{Recording::Open(dir.path())});
}

}  // namespace
}  // namespace aviary
