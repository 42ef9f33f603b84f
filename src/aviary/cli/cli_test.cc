// End-to-end tests of the `aviary` binary (run as a child process, as a user would) and of
// the library functions behind its calib commands.
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include "aviary/calib/calibration_io.h"
#include "aviary/cli/calib_commands.h"
#include "aviary/geometry/synthetic_rig.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"
#include "aviary/cli/run_aviary.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

using testing::RunAviary;
using testing::RunResult;

std::vector<Eigen::Vector3d> RandomAviaryPoints(int n) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(0.0, 6.0), uy(0.0, 2.4), uz(0.0, 2.4);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i) points.emplace_back(ux(rng), uy(rng), uz(rng));
  return points;
}

// Largest pixel difference over the points each camera of `a` sees; counts comparisons.
double MaxPixelDifference(const Rig& a, const Rig& b, int* compared) {
  double worst = 0;
  *compared = 0;
  for (std::size_t c = 0; c < a.size(); ++c) {
    for (const auto& x : RandomAviaryPoints(1000)) {
      if (!a.cameras()[c].Sees(x)) continue;
      const auto pa = a.cameras()[c].Project(x);
      const auto pb = b.cameras()[c].Project(x);
      if (!pb) return INFINITY;
      worst = std::max(worst, (*pa - *pb).norm());
      ++*compared;
    }
  }
  return worst;
}

TEST(Cli, VersionHelpAndUnknownCommands) {
  testing::TempDir dir;
  RunResult r = RunAviary(dir, "--version");
  EXPECT_EQ(r.status, 0);
  EXPECT_THAT(r.out, HasSubstr("aviary 0."));
  r = RunAviary(dir, "--help");
  EXPECT_EQ(r.status, 0);
  EXPECT_THAT(r.out, HasSubstr("calib"));
  r = RunAviary(dir, "calib convert --help");
  EXPECT_EQ(r.status, 0);
  EXPECT_THAT(r.out, HasSubstr("--from"));
  EXPECT_THAT(r.out, HasSubstr("--config"));
  r = RunAviary(dir, "fly-away");
  EXPECT_EQ(r.status, 2);
  r = RunAviary(dir, "calib convert --in x.toml");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--out is required"));
}

// The acceptance check, through the binary: a Kalibr file of 8 cameras converted to
// anipose TOML and to OpenCV YAML and back projects 1,000 random world points to the same
// pixels (max difference <= 1e-6 px) through every route.
TEST(Cli, KalibrThroughEveryFormatAndBackProjectsTheSame) {
  testing::TempDir dir;
  BoxRigOptions options;
  options.distortion = {-0.21, 0.09, 4e-4, -3e-4, 0.0};  // Kalibr's radtan has no k3
  WriteCalibration(MakeBoxRig(options), dir / "rig-camchain.yaml", CalibrationFormat::kKalibr);
  const Rig original = ReadCalibration(dir / "rig-camchain.yaml");
  ASSERT_EQ(original.size(), 8u);

  const std::vector<std::pair<std::string, std::string>> routes = {
      {"rig-camchain.yaml", "a.toml"}, {"rig-camchain.yaml", "b.yml"},
      {"a.toml", "a-back-camchain.yaml"}, {"b.yml", "b-back-camchain.yaml"},
      {"a.toml", "c.yaml"}, {"c.yaml", "c-back.toml"},
  };
  for (const auto& [in, out] : routes) {
    const RunResult r = RunAviary(
        dir, fmt::format("calib convert --in '{}' --out '{}'", (dir / in).string(), (dir / out).string()));
    ASSERT_EQ(r.status, 0) << in << " -> " << out << ": " << r.err;
    EXPECT_TRUE(fs::exists(dir / (out + ".options.toml")));
    int compared = 0;
    EXPECT_LE(MaxPixelDifference(original, ReadCalibration(dir / out), &compared), 1e-6) << out;
    EXPECT_GT(compared, 1000) << "too few points seen to compare";
  }
  EXPECT_EQ(DetectCalibrationFormat(dir / "b.yml"), CalibrationFormat::kOpenCv);
  EXPECT_EQ(DetectCalibrationFormat(dir / "a-back-camchain.yaml"), CalibrationFormat::kKalibr);
  // The effective options record what was done and can be re-used as --config.
  const std::string effective = ReadTextFile(dir / "a.toml.options.toml");
  EXPECT_THAT(effective, HasSubstr("command = 'calib convert'"));
  EXPECT_THAT(effective, HasSubstr("a.toml"));
}

TEST(Cli, CheckWithANanFocalLengthNamesTheCameraAndField) {
  testing::TempDir dir;
  WriteCalibration(MakeBoxRig(), dir / "rig.toml", CalibrationFormat::kAnipose);
  std::string text = ReadTextFile(dir / "rig.toml");
  // Corrupt cam3's fx (first entry of its matrix).
  const auto section = text.find("[cam_3]");
  ASSERT_NE(section, std::string::npos) << text;
  const auto matrix = text.find("matrix", section);
  const auto first = text.find_first_of("0123456789", text.find('[', text.find('[', matrix) + 1));
  const auto end = text.find_first_of(",", first);
  text.replace(first, end - first, "nan");
  { std::ofstream(dir / "rig.toml") << text; }

  const RunResult r = RunAviary(dir, fmt::format("calib check '{}'", (dir / "rig.toml").string()));
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.err, HasSubstr("cam3"));
  EXPECT_THAT(r.err, HasSubstr("fx"));
  EXPECT_THAT(r.err, HasSubstr("matrix"));
  EXPECT_THAT(r.err, Not(HasSubstr("terminate")));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;  // one message

  // Converting it fails the same way and writes nothing.
  const RunResult c = RunAviary(dir, fmt::format("calib convert --in '{}' --out '{}'",
                                                 (dir / "rig.toml").string(),
                                                 (dir / "out.yml").string()));
  EXPECT_EQ(c.status, 2);
  EXPECT_FALSE(fs::exists(dir / "out.yml"));
  EXPECT_FALSE(fs::exists(dir / "out.yml.options.toml"));
}

TEST(Cli, ExampleCheckAndConfigFile) {
  testing::TempDir dir;
  { std::ofstream(dir / "example.toml") << "width = 960\nheight = 600\n"; }
  RunResult r = RunAviary(dir, fmt::format("calib example --config '{}' --out '{}' --height 640",
                                           (dir / "example.toml").string(),
                                           (dir / "rig.toml").string()));
  ASSERT_EQ(r.status, 0) << r.err;
  const Rig rig = ReadCalibration(dir / "rig.toml");
  ASSERT_EQ(rig.size(), 8u);
  EXPECT_EQ(rig.cameras()[0].intrinsics().width, 960);   // from the config file
  EXPECT_EQ(rig.cameras()[0].intrinsics().height, 640);  // the flag wins
  EXPECT_THAT(ReadTextFile(dir / "rig.toml.options.toml"), HasSubstr("height = 640"));

  r = RunAviary(dir, fmt::format("calib check '{}'", (dir / "rig.toml").string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("8 cameras"));
  EXPECT_THAT(r.out, HasSubstr("cam7"));
  EXPECT_THAT(r.out, HasSubstr("baseline"));

  { std::ofstream(dir / "bad.toml") << "widht = 960\n"; }
  r = RunAviary(dir, fmt::format("calib example --config '{}' --out '{}'",
                                 (dir / "bad.toml").string(), (dir / "x.toml").string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("unknown option 'widht'"));
  EXPECT_FALSE(fs::exists(dir / "x.toml"));
  r = RunAviary(dir, fmt::format("calib example --width -5 --out '{}'", (dir / "x.toml").string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("image size -5x1200"));
}

TEST(Cli, CheckAgainstARecording) {
  testing::TempDir dir;
  BoxRigOptions options;
  options.width = 64;
  options.height = 40;
  WriteCalibration(MakeBoxRig(options), dir / "rig.toml", CalibrationFormat::kAnipose);
  fs::create_directory(dir / "rec");
  for (int i = 0; i < 8; ++i) {
    cv::VideoWriter writer((dir / "rec" / fmt::format("cam{}.mkv", i)).string(), cv::CAP_FFMPEG,
                           cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 40.0,
                           cv::Size(64, i == 5 ? 48 : 40), true);
    for (int f = 0; f < 3; ++f) writer.write(cv::Mat(i == 5 ? 48 : 40, 64, CV_8UC3, cv::Scalar(f)));
  }
  CalibCheckOptions check;
  check.calibration = dir / "rig.toml";
  check.recording = dir / "rec";
  try {
    CheckCalibration(check);
    ADD_FAILURE() << "cam5 has the wrong height";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("camera 'cam5': the calibration says 64x40"));
  }
  cv::VideoWriter writer((dir / "rec" / "cam5.mkv").string(), cv::CAP_FFMPEG,
                         cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 40.0, cv::Size(64, 40), true);
  for (int f = 0; f < 3; ++f) writer.write(cv::Mat(40, 64, CV_8UC3, cv::Scalar(f)));
  writer.release();
  const RunResult r = RunAviary(dir, fmt::format("calib check '{}' --recording '{}'",
                                                 (dir / "rig.toml").string(),
                                                 (dir / "rec").string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("8 videos, 3 frames in common"));
  EXPECT_THAT(r.out, HasSubstr("every camera has a video of its calibrated size"));
}

TEST(Cli, ConvertRefusesToOverwriteItsInput) {
  testing::TempDir dir;
  WriteCalibration(MakeBoxRig(), dir / "rig.toml", CalibrationFormat::kAnipose);
  CalibConvertOptions options;
  options.in = dir / "rig.toml";
  options.out = dir / "rig.toml";
  EXPECT_THROW(ConvertCalibration(options), InputError);
  options.out = dir / "rig.txt";
  EXPECT_THROW(ConvertCalibration(options), InputError);  // unknown extension
  EXPECT_FALSE(fs::exists(dir / "rig.txt"));
}


// `aviary eval mot` end to end on the hand-worked case of
// MotMetrics.TwoObjectsThreeFramesEveryFigureByHand (mot_metrics_test.cc has the arithmetic).
TEST(Cli, EvalMotPrintsAndWritesEveryFigure) {
  testing::TempDir dir;
  {
    std::ofstream gt(dir / "gt.txt");
    for (int frame = 1; frame <= 3; ++frame) {
      gt << frame << ",1,-1,-1,-1,-1,1,0,0,0\n" << frame << ",2,-1,-1,-1,-1,1,1,0,0\n";
    }
    std::ofstream(dir / "pred.txt") << "1,10,-1,-1,-1,-1,1,0.018,0,0\n"
                                       "1,11,-1,-1,-1,-1,1,1.053,0,0\n"
                                       "2,10,-1,-1,-1,-1,1,0.004,0,0\n"
                                       "3,10,-1,-1,-1,-1,1,1.012,0,0\n"
                                       "3,11,-1,-1,-1,-1,1,0.034,0,0\n";
  }
  const std::string files =
      fmt::format("--gt '{}' --pred '{}'", (dir / "gt.txt").string(), (dir / "pred.txt").string());
  const fs::path json = dir / "eval.json";
  RunResult r = RunAviary(
      dir, fmt::format("eval mot {} --format mot3d --json '{}'", files, json.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("MOTA         0.5000"));
  EXPECT_THAT(r.out, HasSubstr("IDF1         0.5455"));  // 6/11
  EXPECT_THAT(r.out, HasSubstr("IDSW 2  Frag 1"));
  EXPECT_THAT(r.out, HasSubstr("HOTA 0.4351"));
  const nlohmann::json j = nlohmann::json::parse(ReadTextFile(json));
  EXPECT_NEAR(j["clear"]["mota"].get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(j["clear"]["motp"].get<double>(), 0.0242, 1e-12);
  EXPECT_EQ(j["clear"]["id_switches"].get<int>(), 2);
  EXPECT_NEAR(j["identity"]["idf1"].get<double>(), 6.0 / 11.0, 1e-12);
  EXPECT_NEAR(j["hota"]["hota"].get<double>(), 0.435089, 1e-6);
  EXPECT_EQ(j["hota"]["per_alpha"].size(), 19u);
  EXPECT_EQ(j["dist"].get<double>(), 0.1);
  // The effective options repeat the run as --config (they hold both --iou and --dist).
  const fs::path effective = dir / "eval.json.options.toml";
  ASSERT_TRUE(fs::exists(effective));
  r = RunAviary(dir, fmt::format("eval mot --config '{}' --json '{}'", effective.string(),
                                 (dir / "again.json").string()));
  ASSERT_EQ(r.status, 0) << r.err;
  nlohmann::json again = nlohmann::json::parse(ReadTextFile(dir / "again.json"));
  EXPECT_EQ(again["clear"], j["clear"]);
  EXPECT_EQ(again["hota"], j["hota"]);

  // A tighter --dist: of the five near pairs (0.018, 0.053, 0.004, 0.012, 0.034 m) only the
  // three under 0.02 m match; 11's two rows become false positives.
  r = RunAviary(dir, fmt::format("eval mot {} --format mot3d --dist 0.02", files));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("distance <= 0.02 m"));
  EXPECT_THAT(r.out, HasSubstr("GT 6  TP 3  FP 2  FN 3"));  // only 0.018, 0.004, 0.012 match

  // Usage errors: one message, exit 2, nothing written.
  const fs::path none = dir / "none.json";
  r = RunAviary(dir, fmt::format("eval mot {} --format mot3d --iou 0.5 --json '{}'", files,
                                 none.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--iou is for mot2d"));
  r = RunAviary(dir, fmt::format("eval mot {} --format mot2d --iou 0.5 --dist 0.2", files));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("not both"));
  r = RunAviary(dir, fmt::format("eval mot {} --format mot3d --dist -1", files));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--dist -1"));
  r = RunAviary(dir, fmt::format("eval mot {} --format 3d", files));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--format: unknown MOT format '3d'"));
  r = RunAviary(dir,
                fmt::format("eval mot --pred '{}' --format mot3d", (dir / "pred.txt").string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--gt is required"));
  { std::ofstream(dir / "bad.txt") << "1,10,-1,-1,-1,-1,1,0,0,0\n1,10,-1,-1,-1,-1,1,0,0,0\n"; }
  r = RunAviary(dir, fmt::format("eval mot --gt '{}' --pred '{}' --format mot3d --json '{}'",
                                 (dir / "gt.txt").string(), (dir / "bad.txt").string(),
                                 none.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("bad.txt:2: frame 1 has id 10 twice"));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(none));
  EXPECT_FALSE(fs::exists(dir / "none.json.options.toml"));
}

TEST(Cli, EvalMot2dIgnoresGroundTruthMarkedZero) {
  testing::TempDir dir;
  // Frame 1: gt 1 and a gt 2 whose "consider" flag is 0; the prediction covers gt 1 with
  // IoU 0.9 (10 x 9 inside 10 x 10) and has nothing on gt 2: no miss, MOTA 1,
  // MOTP = 1 - 0.9 = 0.1.
  std::ofstream(dir / "gt.txt") << "1,1,0,0,10,10,1,1,1\n1,2,50,50,10,10,0,1,1\n";
  std::ofstream(dir / "pred.txt") << "1,4,0,0,10,9,0.7,-1,-1,-1\n";
  const RunResult r = RunAviary(dir, fmt::format("eval mot --gt '{}' --pred '{}' --format mot2d",
                                                 (dir / "gt.txt").string(),
                                                 (dir / "pred.txt").string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("1 rows, 1 ids (1 rows with conf 0 ignored)"));
  EXPECT_THAT(r.out, HasSubstr("MOTA         1.0000"));
  EXPECT_THAT(r.out, HasSubstr("MOTP         0.1000   mean 1 - IoU"));
}
}  // namespace
}  // namespace aviary

namespace aviary {
namespace {

// docs/cli.md holds the option tables; they must be what the binary says.
TEST(Cli, DocsHoldTheCurrentOptionTables) {
  testing::TempDir dir;
  const RunResult r = RunAviary(dir, "options --markdown");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string docs = ReadTextFile(fs::path(AVIARY_SOURCE_DIR) / "docs" / "cli.md");
  EXPECT_NE(docs.find(r.out), std::string::npos)
      << "docs/cli.md is out of date: regenerate its tables with 'aviary options --markdown'";
}

}  // namespace
}  // namespace aviary

namespace aviary {
namespace {

TEST(Cli, SimulateWritesADatasetAndItsOptions) {
  testing::TempDir dir;
  const std::string out = (dir / "d").string();
  RunResult r = RunAviary(dir, fmt::format("simulate --seed 3 --duration 20 --no-render --out '{}'", out));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("15 birds, 800 frames"));
  const std::string options = ReadTextFile(dir / "d" / "options.toml");
  EXPECT_THAT(options, HasSubstr("seed = 3"));
  EXPECT_THAT(options, HasSubstr("[behaviour]"));
  // The effective options reproduce the run.
  r = RunAviary(dir, fmt::format("simulate --config '{}/options.toml' --out '{}'", out,
                                 (dir / "e").string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(ReadTextFile(dir / "d" / "truth" / "trajectories.csv"),
            ReadTextFile(dir / "e" / "truth" / "trajectories.csv"));
  r = RunAviary(dir, fmt::format("simulate --no-render --birds 0 --out '{}'", (dir / "f").string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--birds 0"));
  EXPECT_FALSE(fs::exists(dir / "f"));
}

}  // namespace
}  // namespace aviary
