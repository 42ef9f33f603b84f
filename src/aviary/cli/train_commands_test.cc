// `aviary detect train` on a tiny simulated scene, then `aviary detect --model` with it and
// `aviary eval detections`, as a user would.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <regex>
#include <tuple>

#include <nlohmann/json.hpp>

#include "aviary/cli/run_aviary.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::RunAviary;
using testing::RunShell;
using testing::RunResult;

TEST(DetectTrainCli, TrainsOnASimulatedSceneAndFindsPerchedBirds) {
  testing::TempDir dir;
  const fs::path sim = dir / "sim", model = dir / "m.pt", rle = dir / "d.rle",
                 json = dir / "eval.json";
  RunResult r = RunAviary(dir, fmt::format("simulate --seed 1 --duration 3 --width 240 "
                                           "--height 150 --codec ffv1 --out '{}'",
                                           sim.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  r = RunAviary(dir, fmt::format("detect train --dataset '{}' --out '{}' --frames 12 --epochs 8 "
                                 "--steps 40 --batch 8 --crop 48 --input-scale 1 "
                                 "--widths 8,16,32 --threads 2 --seed 3 --lr 5e-3 "
                                 "--bird-crops 0.3",
                                 sim.string(), model.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("epoch 8 of 8"));
  std::smatch m;
  const std::regex loss("loss ([0-9.]+) -> ([0-9.]+)");
  ASSERT_TRUE(std::regex_search(r.out, m, loss)) << r.out;
  EXPECT_LT(std::stod(m[2]), 0.6 * std::stod(m[1]));  // the loss falls (measured: 0.28x)
  // Held-out bird pixels (mostly perched birds: they are ~90% of the truth) are found
  // (measured: recall 0.94, precision 0.16 after these 320 steps).
  const std::regex pixels("recall ([0-9.]+)");
  ASSERT_TRUE(std::regex_search(r.out, m, pixels)) << r.out;
  EXPECT_GT(std::stod(m[1]), 0.7);
  EXPECT_TRUE(fs::exists(fs::path(model.string() + ".options.toml")));

  r = RunAviary(dir, fmt::format("detect --recording '{}' --out '{}' --model '{}' --no-motion "
                                 "--start 60 --frames 10",
                                 (sim / "recording").string(), rle.string(), model.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  // No --score-threshold at training or here: the model's own, none.
  EXPECT_THAT(r.err, HasSubstr("CNN detection: learned " + model.string() +
                               " (threshold 0.5, core threshold 0.5, min area 6)"));
  EXPECT_THAT(r.err, HasSubstr("(score >= 0, mask > 0.5)"));
  r = RunAviary(dir, fmt::format("eval detections --dataset '{}' --detections '{}' --json '{}' "
                                 "--min-pixels 10",
                                 sim.string(), rle.string(), json.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto result = nlohmann::json::parse(ReadTextFile(json));
  // Background subtraction finds almost no perched bird (recall ~0.02, docs/detect.md);
  // these 320 steps find some as instances at IoU 0.5 (measured 0.29 over frames 60..79;
  // 100 steps found none: the map is all bird at first).
  std::cerr << "perched recall " << result["perched"]["recall"] << "\n";
  EXPECT_GT(result["perched"]["recall"].get<double>(), 0.1);

  // Bad inputs are one clear line and exit status 2.
  r = RunAviary(dir, fmt::format("detect train --dataset '{}' --out '{}'", sim.string(),
                                 (dir / "m.onnx").string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("must end in .pt"));
  r = RunAviary(dir, fmt::format("detect train --out '{}'", model.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("give either --dataset"));
  r = RunAviary(dir, fmt::format("detect train --dataset '{}' --out '{}' --score-threshold 1.5",
                                 sim.string(), (dir / "s.pt").string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--score-threshold 1.5: in [0, 1)"));
  EXPECT_FALSE(fs::exists(dir / "s.pt"));
  WriteFileAtomically(dir / "bad.pt", "aviary-segnet 1\nwidths 8 16\n");
  r = RunAviary(dir, fmt::format("detect --recording '{}' --out '{}' --model '{}'",
                                 (sim / "recording").string(), (dir / "x.rle").string(),
                                 (dir / "bad.pt").string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("bad.pt: not a valid learned segmenter model"));
  EXPECT_FALSE(fs::exists(dir / "x.rle"));
}

// `--dataset A,B`: frames from each, one model; datasets of two widths, or one given twice,
// are refused before anything is written.
TEST(DetectTrainCli, TrainsOnSeveralDatasets) {
  testing::TempDir dir;
  const fs::path a = dir / "a", b = dir / "b", narrow = dir / "narrow", model = dir / "m.pt";
  for (const auto& [path, seed, width, height] :
       {std::tuple{a, 1, 240, 150}, std::tuple{b, 2, 240, 150}, std::tuple{narrow, 3, 160, 100}}) {
    const RunResult r = RunAviary(
        dir, fmt::format("simulate --seed {} --duration 1 --width {} --height {} --codec ffv1 "
                         "--out '{}'",
                         seed, width, height, path.string()));
    ASSERT_EQ(r.status, 0) << r.err;
  }
  const std::string train =
      "detect train --frames 4 --epochs 1 --steps 2 --batch 2 --crop 32 "
      "--input-scale 1 --widths 8,16 --threads 1 ";
  const std::regex counts("([0-9]+) training images, ([0-9]+) held out");
  std::smatch m;
  RunResult r =
      RunAviary(dir, train + fmt::format("--dataset '{}' --out '{}'", a.string(), model.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_TRUE(std::regex_search(r.err, m, counts)) << r.err;
  const int one_train = std::stoi(m[1]), one_held = std::stoi(m[2]);
  EXPECT_GT(one_train, 0);
  EXPECT_GT(one_held, 0);
  r = RunAviary(dir, train + fmt::format("--dataset '{},{}' --out '{}'", a.string(), b.string(),
                                         model.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_TRUE(std::regex_search(r.err, m, counts)) << r.err;
  EXPECT_EQ(std::stoi(m[1]), 2 * one_train);  // the same cameras and --frames in both
  EXPECT_EQ(std::stoi(m[2]), 2 * one_held);

  const fs::path refused = dir / "refused.pt";
  r = RunAviary(dir, train + fmt::format("--dataset '{},{}' --out '{}'", a.string(),
                                         narrow.string(), refused.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("videos are 160 pixels wide"));
  EXPECT_THAT(r.err, HasSubstr("need one frame width"));
  r = RunAviary(dir, train + fmt::format("--dataset '{},{}' --out '{}'", a.string(), a.string(),
                                         refused.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("is given twice"));
  r = RunAviary(dir,
                train + fmt::format("--dataset '{},' --out '{}'", a.string(), refused.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("an empty name in the list"));
  EXPECT_FALSE(fs::exists(refused));
}

// scripts/train-reference-segmenter.sh, the recipe of docs/detect.md's full-resolution
// figures, at its shortest (3 s scenes, one epoch; about 80 s on 2 cores): the three scenes
// are rendered, one model is trained on them, and the model carries the figures' inference
// settings. Its argument errors come before anything is written.
TEST(TrainReferenceScript, RendersTrainsAndStoresTheInferenceSettings) {
  testing::TempDir dir;
  const fs::path cli = AVIARY_CLI_PATH;
  const fs::path build = cli.parent_path().parent_path().parent_path().parent_path();
  ASSERT_TRUE(fs::exists(build / "src/aviary/cli/aviary")) << cli;
  const fs::path script = fs::path(AVIARY_SOURCE_DIR) / "scripts/train-reference-segmenter.sh";
  const auto run = [&](const std::string& args) {
    return RunShell(dir, fmt::format("AVIARY_REF_DURATION=3 AVIARY_REF_EPOCHS=1 '{}' {}",
                                     script.string(), args));
  };
  const fs::path out = dir / "ref";
  RunResult r = run(fmt::format("'{}' '{}' 4", build.string(), out.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  for (const int seed : {2, 3, 6}) {
    EXPECT_TRUE(fs::exists(out / fmt::format("train-s{}-960/dataset.toml", seed))) << seed;
  }
  // The default crop power (0.5) and a seed other than 1 name the file.
  const fs::path model = out / "M3Lp0.5s4.pt";
  ASSERT_TRUE(fs::exists(model)) << r.out << r.err;
  EXPECT_THAT(r.err, HasSubstr("epoch 1 of 1"));
  EXPECT_THAT(ReadTextFile(fs::path(model.string() + ".options.toml")),
              HasSubstr("\nbird_crop_power = 0.5\n"));
  const std::string bytes = ReadTextFile(model);
  const std::string header = bytes.substr(0, bytes.find("payload_bytes"));
  for (const char* line :
       {"\nwidths 8 16 32 64\n", "\nhead centre\n", "\nthreshold 0.8\n", "\ncore_threshold 0.3\n",
        "\nmin_score 0.9\n", "\nmin_area 20\n", "train-s2-960", "train-s6-960", "seed 4"}) {
    EXPECT_THAT(header, HasSubstr(line));
  }

  const fs::path other = dir / "other";
  r = run(fmt::format("'{}'", build.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("usage:"));
  r = run(fmt::format("'{}' '{}' x1", build.string(), other.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("TRAINING_SEED must be a non-negative integer (got 'x1')"));
  r = RunShell(dir, fmt::format("AVIARY_REF_CROP_POWER=2.5 '{}' '{}' '{}'", script.string(),
                                build.string(), other.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("AVIARY_REF_CROP_POWER must be a number in [-1, 2] (got '2.5')"));
  r = run(fmt::format("'{}' '{}'", (dir / "nobuild").string(), other.string()));
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.err, HasSubstr("no aviary binary at"));
  EXPECT_FALSE(fs::exists(other));
}

}  // namespace
}  // namespace aviary
