// The `aviary wild` commands run as a user would, on the tiny hand-made dataset.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include "aviary/util/atomic_file.h"
#include "aviary/util/csv.h"
#include "aviary/cli/run_aviary.h"
#include "aviary/util/testing.h"
#include "aviary/wild/test_dataset.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

using testing::RunAviary;
using testing::RunResult;

TEST(WildCli, InfoStatsAndEval) {
  testing::TempDir dir;
  const auto sequences = testing::WriteTinyWildDataset(dir / "data");
  const std::string data = (dir / "data").string();

  RunResult r = RunAviary(dir, fmt::format("wild info '{}'", data));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("sequences: 3 stationary, 2 motion"));
  EXPECT_THAT(r.out, HasSubstr("4 cameras, 30 frames in common"));

  r = RunAviary(dir,
                fmt::format("wild stats '{}' --json '{}'", data, (dir / "stats.json").string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("3 stationary and 2 motion sequences"));
  // Motion lengths 10 and 25 frames: the median is 17.5.
  const auto stats = nlohmann::json::parse(ReadTextFile(dir / "stats.json"));
  EXPECT_DOUBLE_EQ(stats["motion_frames"]["p50"]["value"].get<double>(), 17.5);
  EXPECT_TRUE(fs::exists(dir / "stats.json.options.toml"));

  // Seq 2 predicted 5 cm off its end point, seq 4 missing.
  const Eigen::Vector3d p = sequences[1].end_head + Eigen::Vector3d(0, 0.05, 0);
  WriteFileAtomically(dir / "pred.csv", fmt::format("seq_id,x,y,z\n2,{},{},{}\n", CsvNumber(p.x()),
                                                    CsvNumber(p.y()), CsvNumber(p.z())));
  const std::string eval = fmt::format("wild eval --dataset '{}' --pred '{}' --json '{}'", data,
                                       (dir / "pred.csv").string(), (dir / "eval.json").string());
  r = RunAviary(dir, eval);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("Length      Count  AC0.1  AC0.3  AC0.5  AC1.0"));
  EXPECT_THAT(r.out, HasSubstr("<=100           2   0.50   0.50   0.50   0.50"));
  EXPECT_THAT(r.err, HasSubstr("1 of 2 motion sequences have no prediction"));
  EXPECT_THAT(r.err, HasSubstr("seq_id 4"));
  const auto json = nlohmann::json::parse(ReadTextFile(dir / "eval.json"));
  EXPECT_EQ(json["missing"], 1);
  EXPECT_DOUBLE_EQ(json["overall"]["AC0.1"].get<double>(), 0.5);
  EXPECT_EQ(json["bins"][0]["count"], 2);
  EXPECT_THAT(ReadTextFile(dir / "eval.json.options.toml"), HasSubstr("command = 'wild eval'"));

  // A bad row: one message naming the line, exit 2, no JSON left behind.
  fs::remove(dir / "eval.json");
  WriteFileAtomically(dir / "pred.csv", "seq_id,x,y,z\n2,1,1,1\n3,1,1,1\n");
  r = RunAviary(dir, eval);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("pred.csv:3: seq_id 3 is a stationary sequence"));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(dir / "eval.json"));
  r = RunAviary(dir, fmt::format("wild info '{}'", (dir / "nope").string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("does not exist"));
}

TEST(WildCli, ShowWritesTheVideoAndItsOptions) {
  testing::TempDir dir;
  testing::WriteTinyWildDataset(dir / "data");
  const fs::path out = dir / "seq.mp4";
  RunResult r =
      RunAviary(dir, fmt::format("wild show '{}' --seq 1 --preroll 5 --scale 0.5 --out '{}'",
                                 (dir / "data").string(), out.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("28 frames, 3 of pre-roll"));  // 25 + 3: seq 4 starts at frame 3
  cv::VideoCapture video(out.string(), cv::CAP_FFMPEG);
  ASSERT_TRUE(video.isOpened());
  EXPECT_EQ(video.get(cv::CAP_PROP_FRAME_COUNT), 28);
  EXPECT_EQ(video.get(cv::CAP_PROP_FRAME_WIDTH), 64);   // 2 x 32
  EXPECT_EQ(video.get(cv::CAP_PROP_FRAME_HEIGHT), 64);  // 2 x 20 + 24
  EXPECT_TRUE(fs::exists(dir / "seq.mp4.options.toml"));

  r = RunAviary(dir, fmt::format("wild show '{}' --seq 0 --scale 0 --out '{}'",
                                 (dir / "data").string(), (dir / "x.mp4").string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--scale must be in (0, 4]"));
  EXPECT_THAT(r.err, Not(HasSubstr("internal")));
  EXPECT_FALSE(fs::exists(dir / "x.mp4"));
}

}  // namespace
}  // namespace aviary
