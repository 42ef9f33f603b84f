#include "aviary/wild/stats.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "aviary/util/testing.h"
#include "aviary/wild/test_dataset.h"

namespace aviary {
namespace {

using ::testing::HasSubstr;

TEST(WildStats, LinearQuantileIsNumpysDefault) {
  // numpy.percentile([1, 2, 3, 4, 5], [10, 50, 90]) == [1.4, 3.0, 4.6]
  EXPECT_DOUBLE_EQ(LinearQuantile({5, 3, 1, 4, 2}, 0.1), 1.4);
  EXPECT_DOUBLE_EQ(LinearQuantile({5, 3, 1, 4, 2}, 0.5), 3.0);
  EXPECT_DOUBLE_EQ(LinearQuantile({5, 3, 1, 4, 2}, 0.9), 4.6);
  EXPECT_DOUBLE_EQ(LinearQuantile({1, 2, 3, 4, 5}, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(LinearQuantile({1, 2, 3, 4, 5}, 1.0), 5.0);
  EXPECT_DOUBLE_EQ(LinearQuantile({7}, 0.9), 7.0);
  EXPECT_TRUE(std::isnan(LinearQuantile({}, 0.5)));
}

// A hand-made dataset: stationary lengths 40..200 frames at 40 Hz (1..5 s, in shuffled
// order), motion lengths 10, 20, 30, 40 frames whose endpoints are 1, 2, 3 and 2 m apart.
// Expected values by numpy's rule: 1.4 / 3 / 4.6 s; 13 / 25 / 37 frames; mean 2 m.
TEST(WildStats, PercentilesAndDistanceOfAHandMadeDataset) {
  testing::TempDir dir;
  std::vector<WildSequence> sequences;
  long start = 0;
  auto add = [&](SequenceKind kind, long length, Eigen::Vector3d offset) {
    WildSequence s;
    s.kind = kind;
    s.seq_id = static_cast<long>(sequences.size());
    s.start_frame = frame_t(start);
    s.end_frame = frame_t(start + length - 1);
    s.start_head = {1, 1, 1};
    s.end_head = s.start_head + offset;
    start += length;
    sequences.push_back(s);
  };
  using K = SequenceKind;
  for (long length : {120, 40, 200, 80, 160}) add(K::kStationary, length, {0, 0, 0.05});
  add(K::kMotion, 30, {1, 2, 2});
  add(K::kMotion, 10, {1, 0, 0});
  add(K::kMotion, 40, {0, 2, 0});
  add(K::kMotion, 20, {0, 0, 2});
  WildManifest manifest;
  manifest.fps = 40;
  manifest.frames = start;
  testing::WriteWildDatasetFiles(dir.path(), manifest, testing::TinyWildRig(),
                                 {{bird_t(0), "Red+Green", Sex::kMale}}, sequences, {});
  const WildStats stats = ComputeWildStats(WildDataset::Open(dir.path()));
  EXPECT_EQ(stats.stationary_count, 5);
  EXPECT_EQ(stats.motion_count, 4);
  const double tolerance = 1e-12;
  EXPECT_NEAR(stats.stationary_seconds[0], 1.4, tolerance);
  EXPECT_NEAR(stats.stationary_seconds[1], 3.0, tolerance);
  EXPECT_NEAR(stats.stationary_seconds[2], 4.6, tolerance);
  EXPECT_NEAR(stats.motion_frames[0], 13, tolerance);
  EXPECT_NEAR(stats.motion_frames[1], 25, tolerance);
  EXPECT_NEAR(stats.motion_frames[2], 37, tolerance);
  EXPECT_NEAR(stats.mean_motion_distance_m, 2.0, tolerance);

  const std::string text = FormatWildStats(stats);
  EXPECT_THAT(text,
              HasSubstr("stationary duration 50th percentile, s         3      17.6    0.17"));
  EXPECT_THAT(text,
              HasSubstr("motion length 90th percentile, frames         37       180    0.21"));
  EXPECT_THAT(text,
              HasSubstr("motion start-to-end head distance, m           2       1.9    1.05"));
  const nlohmann::json j = WildStatsToJson(stats);
  EXPECT_NEAR(j["motion_frames"]["p10"]["value"].get<double>(), 13, tolerance);
  EXPECT_DOUBLE_EQ(j["stationary_seconds"]["p90"]["paper"].get<double>(), 165);
  EXPECT_NEAR(j["mean_motion_distance_m"]["ratio"].get<double>(), 2.0 / 1.9, tolerance);
}

TEST(WildStats, InfoCountsSequencesBirdsSongsAndTheRecording) {
  testing::TempDir dir;
  testing::WriteTinyWildDataset(dir.path());
  const std::string info = DescribeWildDataset(WildDataset::Open(dir.path()));
  EXPECT_THAT(info, HasSubstr("30 frames at 40 Hz (0.8 s), 4 cameras calibrated"));
  EXPECT_THAT(info, HasSubstr("sequences: 3 stationary, 2 motion"));
  EXPECT_THAT(info, HasSubstr("motion lengths: 2 of <=100 frames, 0 of 101-300, 0 of >300"));
  EXPECT_THAT(info, HasSubstr("songs: 2\n"));
  // bird 0: 2 stationary, 1 motion of 10 frames (0.25 s), 2 songs; bird 1: 1, 1 of 25, 0.
  EXPECT_THAT(info,
              HasSubstr("     0  Pink+Yellow          male            2       1      0.25      2"));
  EXPECT_THAT(info,
              HasSubstr("     1  Blue+Teal            female          1       1      0.62      0"));
  EXPECT_THAT(info, HasSubstr("4 cameras, 30 frames in common, 40 Hz, 64x40"));

  testing::TempDir bare;
  testing::WriteTinyWildDataset(bare.path(), false);
  EXPECT_THAT(DescribeWildDataset(WildDataset::Open(bare.path())), HasSubstr("recording: none"));
}

}  // namespace
}  // namespace aviary
