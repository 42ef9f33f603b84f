// `aviary reconstruct` and `aviary eval candidates` run as a user would, on a small simulated
// scene, from the truth masks (perfect detections) and from background subtraction.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "aviary/cli/run_aviary.h"
#include "aviary/reconstruct/candidates.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::RunAviary;
using testing::RunResult;

class ReconstructCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir;
    const RunResult r = RunAviary(*dir_, fmt::format("simulate --seed 2 --duration 3 --width 480 "
                                                     "--height 300 --out '{}'",
                                                     (*dir_ / "sim").string()));
    ASSERT_EQ(r.status, 0) << r.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path Sim() { return *dir_ / "sim"; }
  static testing::TempDir* dir_;
};
testing::TempDir* ReconstructCli::dir_ = nullptr;

nlohmann::json Evaluate(const testing::TempDir& dir, const fs::path& sim, const fs::path& csv) {
  const fs::path json = dir / (csv.stem().string() + ".json");
  const RunResult r = RunAviary(dir, fmt::format("eval candidates --dataset '{}' --candidates '{}' "
                                                 "--json '{}'",
                                                 sim.string(), csv.string(), json.string()));
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("recall@0.1"));
  return nlohmann::json::parse(ReadTextFile(json));
}

TEST_F(ReconstructCli, TruthMasksGiveMostBirdsWithinTenCentimetres) {
  testing::TempDir dir;
  const fs::path pc = dir / "pc.csv", st = dir / "st.csv", ply = dir / "f10.ply";
  RunResult r = RunAviary(dir, fmt::format("reconstruct --truth-instances '{}' --calibration '{}' "
                                           "--out '{}' --dump-points 10 --points-out '{}'",
                                           Sim().string(), (Sim() / "calibration.toml").string(),
                                           pc.string(), ply.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("wrote"));
  EXPECT_THAT(r.err, HasSubstr("reconstruct: 120 of 120 frames (100%)"));
  EXPECT_TRUE(fs::exists(pc.string() + ".options.toml"));
  const auto frames = ReadCandidates(pc);
  ASSERT_EQ(frames.size(), 120u);
  const std::string points = ReadTextFile(ply);
  EXPECT_THAT(points, HasSubstr("element vertex"));
  EXPECT_THAT(points, HasSubstr("property int label"));

  r = RunAviary(dir, fmt::format("reconstruct --truth-instances '{}' --calibration '{}' "
                                 "--method stereo --out '{}'",
                                 Sim().string(), (Sim() / "calibration.toml").string(), st.string()));
  ASSERT_EQ(r.status, 0) << r.err;

  const auto jp = Evaluate(dir, Sim(), pc), js = Evaluate(dir, Sim(), st);
  EXPECT_GT(jp["birds"].get<long>(), 120 * 5);  // most of the 15 birds are seen by 2+ views
  // Measured on this scene (seed 2, 480x300): pointcloud recall@0.1 0.817, 2.5 ghosts and
  // 0 merges per frame; stereo 0.823 and 1.0 ghosts. The bounds leave room for small
  // changes; a broken method falls far below them.
  EXPECT_GE(jp["recall_0.1"].get<double>(), 0.75);
  EXPECT_GE(js["recall_0.1"].get<double>(), 0.75);
  EXPECT_LE(jp["ghosts_per_frame"].get<double>(), 3.5);
  EXPECT_LE(js["ghosts_per_frame"].get<double>(), 2.0);
  EXPECT_LE(jp["merges_per_frame"].get<double>(), 0.2);
  for (const char* part : {"perched", "flying"}) {
    EXPECT_TRUE(jp[part].contains("recall_0.1")) << part;
  }
  // Bird by bird: the birds' frames and finds add up to the whole; each is scored only where
  // two views or more see it.
  long birds = 0;
  double found = 0;
  for (const auto& bird : jp["per_bird"]) {
    birds += bird["birds"].get<long>();
    found += bird["recall_0.1"].get<double>() * bird["birds"].get<long>();
    EXPECT_GE(bird["mean_views_seeing"].get<double>(), 2.0) << bird["bird"];
    EXPECT_LE(bird["perched"].get<long>(), bird["birds"].get<long>());
  }
  EXPECT_EQ(birds, jp["birds"].get<long>());
  EXPECT_NEAR(found, jp["recall_0.1"].get<double>() * birds, 1e-6 * birds);
  r = RunAviary(dir, fmt::format("eval candidates --dataset '{}' --candidates '{}' --per-bird",
                                 Sim().string(), pc.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("mean views"));
}

TEST_F(ReconstructCli, DetectsFirstWithoutDetections) {
  testing::TempDir dir;
  const fs::path out = dir / "c.csv";
  const RunResult r = RunAviary(dir, fmt::format("reconstruct --recording '{}' --calibration '{}' "
                                                 "--method stereo --out '{}'",
                                                 (Sim() / "recording").string(),
                                                 (Sim() / "calibration.toml").string(), out.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("background-subtraction detection first"));
  EXPECT_EQ(ReadCandidates(out).size(), 120u);
  for (const auto& e : fs::directory_iterator(dir.path())) {
    EXPECT_THAT(e.path().string(), ::testing::Not(HasSubstr("detections-")));  // removed
  }
}

TEST_F(ReconstructCli, BadInputIsOneLineAndNothingWritten) {
  testing::TempDir dir;
  // A calibration without cam7.
  std::string text = ReadTextFile(Sim() / "calibration.toml");
  text = text.substr(0, text.find("[cam_7]"));
  WriteFileAtomically(dir / "seven.toml", text);
  const fs::path out = dir / "c.csv";
  RunResult r = RunAviary(dir, fmt::format("reconstruct --truth-instances '{}' --calibration '{}' "
                                           "--out '{}'",
                                           Sim().string(), (dir / "seven.toml").string(), out.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("camera 'cam7'"));
  r = RunAviary(dir, fmt::format("reconstruct --detections '{}' --calibration '{}' --out '{}' "
                                 "--dbscan-eps nan",
                                 (dir / "none.rle").string(), (Sim() / "calibration.toml").string(),
                                 out.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("eps"));
  r = RunAviary(dir, fmt::format("reconstruct --detections '{}' --calibration '{}' --out '{}'",
                                 (dir / "none.rle").string(), (Sim() / "calibration.toml").string(),
                                 out.string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("none.rle"));
  EXPECT_FALSE(fs::exists(out));
  r = RunAviary(dir, fmt::format("eval candidates --dataset '{}' --candidates '{}'",
                                 Sim().string(), (dir / "none.csv").string()));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("none.csv"));
}

}  // namespace
}  // namespace aviary
