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

// scripts/score-held-out-scenes.sh at its shortest (2 s scenes at 320x200; the ONNX test
// model, which finds coloured blobs, not birds: the script's plumbing and its pooling are what
// is checked, not figures).
TEST(HeldOutScript, ScoresEachSceneAndPoolsTheirCounts) {
  testing::TempDir dir;
  const fs::path build =
      fs::path(AVIARY_CLI_PATH).parent_path().parent_path().parent_path().parent_path();
  const fs::path script = fs::path(AVIARY_SOURCE_DIR) / "scripts/score-held-out-scenes.sh";
  const std::string model =
      (fs::path(AVIARY_SOURCE_DIR) / "src/aviary/detect/testdata/colour_blobs.onnx").string();
  const auto run = [&](const std::string& args) {
    return testing::RunShell(
        dir, fmt::format("AVIARY_HELD_OUT_DURATION=2 AVIARY_HELD_OUT_WIDTH=320 "
                         "AVIARY_HELD_OUT_HEIGHT=200 '{}' {}",
                         script.string(), args));
  };
  const fs::path out = dir / "held";
  RunResult r = run(fmt::format("'{}' '{}' '{}' 4 5", build.string(), model, out.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* line : {"| seed 4 |", "| seed 5 |", "| pooled |", "summary.json"}) {
    EXPECT_THAT(r.out, HasSubstr(line));
  }
  const auto summary = nlohmann::json::parse(ReadTextFile(out / "summary.json"));
  ASSERT_EQ(summary["scenes"].size(), 2u);
  const auto& pooled = summary["pooled"];
  // The pooled counts are the scenes' sums, and each figure is its counts' ratio; the
  // scenes' counts are those of their own eval files.
  for (const auto& [d, state] : std::vector<std::pair<std::string, std::string>>{
           {"fused", "perched"}, {"fused", "flying"}, {"motion", "perched"},
           {"motion", "flying"}}) {
    const std::string key = d + "_" + state;
    long truths = 0, found = 0;
    for (const int seed : {4, 5}) {
      const auto eval =
          nlohmann::json::parse(ReadTextFile(out / fmt::format("{}-s{}.json", d, seed)));
      const auto& scene = summary["scenes"][seed - 4][key];
      EXPECT_EQ(scene["truths"], eval[state]["truths"]) << key << seed;
      EXPECT_EQ(scene["found"], eval[state]["found"]) << key << seed;
      EXPECT_NEAR(scene["recall"].get<double>(), eval[state]["recall"].get<double>(), 1e-12);
      truths += scene["truths"].get<long>();
      found += scene["found"].get<long>();
    }
    EXPECT_EQ(pooled[key]["truths"].get<long>(), truths) << key;
    ASSERT_GT(truths, 0) << key;
    EXPECT_NEAR(pooled[key]["recall"].get<double>(), static_cast<double>(found) / truths, 1e-12);
  }
  for (const char* method : {"pointcloud", "occluders", "split", "stereo"}) {
    long ghosts = 0, duplicates = 0, frames = 0;
    for (const int seed : {4, 5}) {
      const auto eval =
          nlohmann::json::parse(ReadTextFile(out / fmt::format("{}-s{}.json", method, seed)));
      const auto& scene = summary["scenes"][seed - 4][method];
      EXPECT_NEAR(scene["recall_0.1"].get<double>(), eval["recall_0.1"].get<double>(), 1e-9);
      EXPECT_NEAR(scene["ghosts_per_frame"].get<double>(),
                  eval["ghosts_per_frame"].get<double>(), 1e-12);
      ghosts += eval["ghosts"].get<long>();
      duplicates += eval["duplicates"].get<long>();
      frames += eval["frames"].get<long>();
    }
    EXPECT_NEAR(pooled[method]["ghosts_per_frame"].get<double>(),
                static_cast<double>(ghosts) / frames, 1e-12)
        << method;
    EXPECT_NEAR(pooled[method]["duplicates_per_frame"].get<double>(),
                static_cast<double>(duplicates) / frames, 1e-12)
        << method;
  }

  // Bad arguments: a message and nothing written.
  const fs::path other = dir / "other";
  r = run(fmt::format("'{}' '{}'", build.string(), model));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("usage:"));
  r = run(fmt::format("'{}' '{}' '{}'", build.string(), (dir / "none.pt").string(),
                      other.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("no model file"));
  r = run(fmt::format("'{}' '{}' '{}' 9 x", build.string(), model, other.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("each SEED must be a non-negative integer (got 'x')"));
  r = run(fmt::format("'{}' '{}' '{}'", (dir / "nobuild").string(), model, other.string()));
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.err, HasSubstr("no aviary binary at"));
  EXPECT_FALSE(fs::exists(other));
}

}  // namespace
}  // namespace aviary
