// `aviary reconstruct` and `aviary eval candidates` run as a user would, on a small simulated
// scene, from the truth masks (perfect detections) and from background subtraction.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

#include <Eigen/Core>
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

// The definitions of docs/reconstruct.md "Evaluation" on hand-made candidates for frame 0:
// one at every bird's body centre, a second one 4 cm from a bird that has no other bird
// within 0.3 m (a duplicate), and one 0.5 m or more from every bird (a ghost).
TEST_F(ReconstructCli, EvalCountsGhostsMergesAndDuplicates) {
  testing::TempDir dir;
  std::vector<Eigen::Vector3d> centres;
  std::istringstream lines(ReadTextFile(Sim() / "truth/trajectories.csv"));
  std::string line;
  std::getline(lines, line);  // the header
  while (std::getline(lines, line) && line.rfind("0,", 0) == 0) {
    std::vector<double> v;
    std::istringstream fields(line);
    std::string field;
    for (int k = 0; std::getline(fields, field, ',') && k < 8; ++k) {
      if (k >= 2) v.push_back(std::stod(field));
    }
    ASSERT_EQ(v.size(), 6u) << line;
    const Eigen::Vector3d head(v[0], v[1], v[2]), tail(v[3], v[4], v[5]);
    centres.push_back(0.5 * (head + tail));
  }
  ASSERT_GE(centres.size(), 10u);
  const auto nearest_other = [&](const Eigen::Vector3d& x, std::size_t skip) {
    double best = 1e9;
    for (std::size_t b = 0; b < centres.size(); ++b) {
      if (b != skip) best = std::min(best, (centres[b] - x).norm());
    }
    return best;
  };
  std::size_t lonely = centres.size();
  for (std::size_t b = 0; b < centres.size() && lonely == centres.size(); ++b) {
    if (nearest_other(centres[b], b) > 0.3) lonely = b;
  }
  ASSERT_LT(lonely, centres.size());
  Eigen::Vector3d empty(0.5, 0.5, 0.5);
  for (double x = 0.5; x < 6 && nearest_other(empty, centres.size()) < 0.5; x += 0.25) {
    empty.x() = x;
  }
  ASSERT_GE(nearest_other(empty, centres.size()), 0.5);
  CandidateFrame frame;
  frame.frame = frame_t(0);
  for (const Eigen::Vector3d& c : centres) frame.candidates.push_back({c});
  frame.candidates.push_back({centres[lonely] + Eigen::Vector3d(0.04, 0, 0)});
  frame.candidates.push_back({empty});
  const fs::path csv = dir / "hand.csv";
  WriteCandidates(csv, {frame});
  const auto j = Evaluate(dir, Sim(), csv);
  EXPECT_EQ(j["frames"].get<long>(), 1);
  EXPECT_EQ(j["candidates"].get<long>(), static_cast<long>(centres.size()) + 2);
  EXPECT_EQ(j["ghosts"].get<long>(), 1);
  EXPECT_EQ(j["duplicates"].get<long>(), 1);
  EXPECT_EQ(j["merges"].get<long>(), 0);
  EXPECT_DOUBLE_EQ(j["duplicates_per_frame"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["recall_0.05"].get<double>(), 1.0);

  // Without the candidate at the lonely bird the one 4 cm off is its nearest: found, and no
  // longer a duplicate.
  frame.candidates.erase(frame.candidates.begin() + static_cast<long>(lonely));
  WriteCandidates(csv, {frame});
  const auto k = Evaluate(dir, Sim(), csv);
  EXPECT_EQ(k["duplicates"].get<long>(), 0);
  EXPECT_EQ(k["ghosts"].get<long>(), 1);
  EXPECT_DOUBLE_EQ(k["recall_0.1"].get<double>(), 1.0);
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
