// `aviary run` and `aviary wild benchmark` run as a user would, on a small simulated scene.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "aviary/cli/run_aviary.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::RunAviary;
using testing::RunResult;

TEST(PipelineCli, RunThenBenchmarkBothWaysAndBadInput) {
  testing::TempDir dir;
  const fs::path sim = dir / "sim";
  RunResult r = RunAviary(dir, fmt::format("simulate --seed 5 --duration 8 --width 320 "
                                           "--height 200 --out '{}'",
                                           sim.string()));
  ASSERT_EQ(r.status, 0) << r.err;

  // The whole benchmark from the recording, keeping the run's outputs.
  r = RunAviary(dir, fmt::format("wild benchmark --dataset '{}' --open-size 0 --run-out '{}' "
                                 "--json '{}'",
                                 sim.string(), (dir / "run").string(), (dir / "a.json").string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("WILD benchmark: pointcloud method, background subtraction only"));
  EXPECT_THAT(r.out, HasSubstr("Length      Count  AC0.1"));
  EXPECT_THAT(r.out, HasSubstr("x the time of decoding them alone"));
  const auto a = nlohmann::json::parse(ReadTextFile(dir / "a.json"));
  EXPECT_EQ(a["method"], "pointcloud");
  EXPECT_EQ(a["bins"].size(), 3u);
  ASSERT_TRUE(a.contains("sequences"));
  for (const char* f : {"detections.rle", "candidates.csv", "tracks.csv", "tracks_mot3d.txt",
                        "summary.json"}) {
    EXPECT_TRUE(fs::exists(dir / "run" / f)) << f;
  }
  // The same from the kept candidates gives the same table; the oracle is never worse.
  r = RunAviary(dir, fmt::format("wild benchmark --dataset '{}' --candidates '{}' --json '{}'",
                                 sim.string(), (dir / "run" / "candidates.csv").string(),
                                 (dir / "b.json").string()));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto b = nlohmann::json::parse(ReadTextFile(dir / "b.json"));
  EXPECT_EQ(a["overall"], b["overall"]);
  r = RunAviary(dir, fmt::format("wild benchmark --dataset '{}' --candidates '{}' --oracle "
                                 "--json '{}'",
                                 sim.string(), (dir / "run" / "candidates.csv").string(),
                                 (dir / "c.json").string()));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto c = nlohmann::json::parse(ReadTextFile(dir / "c.json"));
  EXPECT_TRUE(c["oracle"].get<bool>());
  EXPECT_GE(c["overall"]["AC1.0"].get<double>(), b["overall"]["AC1.0"].get<double>());
  // Sequence by sequence: the tracker's hypothesis is one of the oracle's leaves.
  ASSERT_EQ(c["sequences"].size(), b["sequences"].size());
  for (std::size_t k = 0; k < b["sequences"].size(); ++k) {
    const auto& tracked = b["sequences"][k];
    const auto& oracle = c["sequences"][k];
    ASSERT_EQ(tracked["seq_id"], oracle["seq_id"]);
    if (!tracked["predicted"].get<bool>()) continue;
    ASSERT_TRUE(oracle["predicted"].get<bool>()) << tracked["seq_id"];
    EXPECT_LE(oracle["distance"].get<double>(), tracked["distance"].get<double>() + 1e-12)
        << tracked["seq_id"];
  }

  // aviary run from the recording with one frame-set in flight: the benchmark's run's files.
  r = RunAviary(dir, fmt::format("run --recording '{}' --open-size 0 --tokens 1 --out '{}'",
                                 (sim / "recording").string(), (dir / "one").string()));
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"detections.rle", "candidates.csv", "tracks_mot3d.txt"}) {
    EXPECT_EQ(ReadTextFile(dir / "one" / f), ReadTextFile(dir / "run" / f)) << f;
  }

  // aviary run from the detections, stereo: its own directory, the MOT file scores.
  r = RunAviary(dir, fmt::format("run --detections '{}' --calibration '{}' --method stereo "
                                 "--out '{}'",
                                 (dir / "run" / "detections.rle").string(),
                                 (sim / "calibration.toml").string(), (dir / "st").string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("from given detections (no video decoded)"));
  r = RunAviary(dir, fmt::format("eval mot --gt '{}' --pred '{}' --format mot3d --dist 0.1",
                                 (sim / "truth" / "gt_mot3d.txt").string(),
                                 (dir / "st" / "tracks_mot3d.txt").string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("MOTA"));

  // Bad input: one line, exit 2, nothing written.
  r = RunAviary(dir, fmt::format("run --recording '{}' --out '{}' --no-motion",
                                 (sim / "recording").string(), (dir / "x").string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--no-motion needs --model"));
  r = RunAviary(dir, fmt::format("run --recording '{}' --out '{}' --model '{}'",
                                 (sim / "recording").string(), (dir / "x").string(),
                                 (dir / "missing.pt").string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("missing.pt"));
  r = RunAviary(dir, fmt::format("run --recording '{}' --out '{}' --tokens -1",
                                 (sim / "recording").string(), (dir / "x").string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--tokens -1: expected >= 0"));
  r = RunAviary(dir, fmt::format("run --out '{}'", (dir / "x").string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--recording is required"));
  EXPECT_FALSE(fs::exists(dir / "x"));
}

}  // namespace
}  // namespace aviary
