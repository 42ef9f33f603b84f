// The reproducible H.264 writer: what it writes decodes to the frames given (within H.264's
// loss), the same frames give the same bytes however many encoders run at once, and bad input
// is refused with a message.
#include "aviary/sim/h264_writer.h"

#include <thread>
#include <vector>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;
using testing::ErrorOf;
using ::testing::HasSubstr;

std::string Bytes(const fs::path& path) { return ReadTextFile(path); }

// A textured background with noise (like the simulator's sensor noise) and a dark disc
// moving across it.
std::vector<cv::Mat> Frames(int count, int width = 128, int height = 96) {
  cv::RNG rng(7);
  cv::Mat background(height, width, CV_8UC3);
  cv::randu(background, 60, 200);
  cv::GaussianBlur(background, background, cv::Size(9, 9), 3);
  std::vector<cv::Mat> frames;
  for (int f = 0; f < count; ++f) {
    cv::Mat frame = background.clone(), noise(frame.size(), CV_8UC3);
    cv::circle(frame, cv::Point(10 + 3 * f, height / 2), 8, cv::Scalar(40, 50, 70), cv::FILLED);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 4);
    frame += noise;
    frames.push_back(frame);
  }
  return frames;
}

void WriteAll(const fs::path& path, const std::vector<cv::Mat>& frames) {
  H264Writer writer(path, frames[0].cols, frames[0].rows, 40);
  for (const cv::Mat& frame : frames) writer.Write(frame);
  writer.Close();
}

TEST(H264Writer, DecodesToTheFramesWrittenWithinTheCodecsLoss) {
  testing::TempDir dir;
  const auto frames = Frames(30);
  WriteAll(dir / "v.mp4", frames);
  cv::VideoCapture video((dir / "v.mp4").string(), cv::CAP_FFMPEG);
  ASSERT_TRUE(video.isOpened());
  EXPECT_DOUBLE_EQ(video.get(cv::CAP_PROP_FPS), 40);
  int count = 0;
  cv::Mat decoded;
  while (video.read(decoded)) {
    ASSERT_LT(count, 30);
    ASSERT_EQ(decoded.size(), frames[count].size());
    // CRF 23 on a noisy texture: measured 33-35 dB.
    EXPECT_GT(cv::PSNR(decoded, frames[count]), 30) << "frame " << count;
    ++count;
  }
  EXPECT_EQ(count, 30);
}

TEST(H264Writer, TheSameFramesGiveTheSameBytesWithEncodersRunningAtOnce) {
  testing::TempDir dir;
  const auto frames = Frames(60);
  WriteAll(dir / "alone.mp4", frames);
  const std::string alone = Bytes(dir / "alone.mp4");
  ASSERT_GT(alone.size(), 1000u);
  std::vector<std::thread> threads;
  for (int i = 0; i < 4; ++i) {
    threads.emplace_back(
        [&, i] { WriteAll(dir / ("at-once-" + std::to_string(i) + ".mp4"), frames); });
  }
  for (auto& t : threads) t.join();
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(Bytes(dir / ("at-once-" + std::to_string(i) + ".mp4")), alone) << i;
  }
}

// libx264's MB-tree reads memory it never wrote: what malloc's fresh memory holds (here set by
// glibc's M_PERTURB; in a render, whatever earlier frames left there) changed the file. This
// test fails without the writer's mbtree=0 (measured on these frames: four fills, four files).
TEST(H264Writer, TheBytesDoNotDependOnWhatFreshMemoryHolds) {
#ifdef __GLIBC__
  testing::TempDir dir;
  const auto frames = Frames(60, 480, 300);
  std::vector<std::string> files;
  for (const int fill : {0, 165, 77, 3}) {
    mallopt(M_PERTURB, fill);
    WriteAll(dir / "v.mp4", frames);
    mallopt(M_PERTURB, 0);
    files.push_back(Bytes(dir / "v.mp4"));
  }
  for (std::size_t i = 1; i < files.size(); ++i) EXPECT_EQ(files[i], files[0]) << "fill " << i;
#else
  GTEST_SKIP() << "needs glibc's M_PERTURB";
#endif
}

TEST(H264Writer, BadInputIsRefusedWithAMessage) {
  testing::TempDir dir;
  EXPECT_THAT(ErrorOf([&] { H264Writer(dir / "odd.mp4", 95, 60, 40); }),
              HasSubstr("need an even width and height"));
  EXPECT_THAT(ErrorOf([&] { H264Writer(dir / "f.mp4", 96, 60, 0); }),
              HasSubstr("fps 0 is invalid"));
  EXPECT_THAT(ErrorOf([&] { H264Writer(dir / "no" / "such" / "v.mp4", 96, 60, 40); }),
              HasSubstr("cannot open"));
  H264Writer writer(dir / "v.mp4", 96, 60, 40);
  EXPECT_THAT(ErrorOf([&] { writer.Write(cv::Mat(60, 97, CV_8UC3)); }), HasSubstr("a 97x60 frame"));
  EXPECT_THAT(ErrorOf([&] { writer.Write(cv::Mat(60, 96, CV_8UC1)); }), HasSubstr("BGR video"));
}

}  // namespace
}  // namespace aviary
