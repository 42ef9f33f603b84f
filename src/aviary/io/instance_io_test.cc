#include "aviary/io/instance_io.h"

#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "aviary/util/error.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

// Maps like real ones (long zero runs, blobs) plus every id value and runs longer than the
// varint's one- and two-byte ranges.
std::vector<cv::Mat> TestMaps(int width, int height, int frames) {
  std::mt19937 rng(9);
  std::vector<cv::Mat> maps;
  for (int f = 0; f < frames; ++f) {
    cv::Mat m = cv::Mat::zeros(height, width, CV_8UC1);
    for (int b = 0; b < 6; ++b) {
      const int x = static_cast<int>(rng() % width), y = static_cast<int>(rng() % height);
      m(cv::Rect(x, y, 9, 5) & cv::Rect(0, 0, width, height)) = static_cast<int>(1 + rng() % 254);
    }
    if (f == 1) {
      for (int i = 0; i < 256; ++i)
        m.at<std::uint8_t>(i / width, i % width) = static_cast<std::uint8_t>(i);
    }
    if (f == 2) m.setTo(255);  // one run of width * height (a three-byte varint)
    maps.push_back(m);
  }
  return maps;
}

TEST(InstanceIoTest, RoundTripIsExact) {
  testing::TempDir dir;
  const int width = 203, height = 131;
  const auto maps = TestMaps(width, height, 5);
  InstanceWriter writer(InstanceFilePath(dir.path(), "cam3"), width, height);
  for (const auto& m : maps) writer.Write(m);
  writer.Close();
  InstanceReader reader(dir.path(), "cam3");
  EXPECT_EQ(reader.width(), width);
  EXPECT_EQ(reader.height(), height);
  ASSERT_EQ(reader.frame_count(), 5);
  cv::Mat back;
  for (const auto& m : maps) {
    ASSERT_TRUE(reader.Read(&back));
    ASSERT_EQ(back.size(), m.size());
    EXPECT_EQ(cv::norm(back, m, cv::NORM_INF), 0);
  }
  EXPECT_FALSE(reader.Read(&back));
  // Mostly-zero maps cost a few bytes a frame, not a raw frame's 26 kB.
  EXPECT_LT(std::filesystem::file_size(InstanceFilePath(dir.path(), "cam3")), 5u * 2000);
}

TEST(InstanceIoTest, TruncatedOrForeignFilesAreInputErrors) {
  testing::TempDir dir;
  const auto path = InstanceFilePath(dir.path(), "cam0");
  {
    InstanceWriter writer(path, 64, 40);
    for (const auto& m : TestMaps(64, 40, 3)) writer.Write(m);
    writer.Close();
  }
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 3);
  InstanceReader reader(path);
  cv::Mat m;
  EXPECT_TRUE(reader.Read(&m));
  EXPECT_TRUE(reader.Read(&m));
  EXPECT_THROW(reader.Read(&m), InputError);

  std::ofstream(dir / "bad.inst") << "not an instance file at all";
  EXPECT_THROW(InstanceReader(dir / "bad.inst"), InputError);
  EXPECT_THROW(InstanceReader(dir.path(), "missing"), InputError);
}

}  // namespace
}  // namespace aviary
