// `aviary track` as a user runs it: candidates made from a simulated scene's truth (noise,
// misses, ghosts) -> tracks.csv + MOT3D, scored against the simulator's gt_mot3d.txt.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "aviary/cli/run_aviary.h"
#include "aviary/cli/track_testing.h"
#include "aviary/social/tracks_input.h"
#include "aviary/track/tracks_io.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/testing.h"
#include "aviary/wild/mot_io.h"
#include "aviary/wild/mot_metrics.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::RunAviary;
using testing::RunResult;

TEST(TrackCli, TracksASimulatedSceneWell) {
  testing::TempDir dir;
  const fs::path sim = dir / "sim", cands = dir / "candidates.csv", tracks = dir / "tracks.csv",
                 mot = dir / "tracks_mot3d.txt";
  RunResult r = RunAviary(
      dir, fmt::format("simulate --seed 2 --duration 30 --no-render --out '{}'", sim.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  testing::TruthCandidatesOptions noisy;  // 1.5 cm noise, 5% misses, 0.3 ghosts a frame
  noisy.seed = 5;
  WriteCandidates(cands, testing::CandidatesFromTruth(sim / "truth" / "trajectories.csv", noisy));
  r = RunAviary(dir, fmt::format("track --candidates '{}' --out '{}' --mot '{}'", cands.string(),
                                 tracks.string(), mot.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("tracks over 1200 frames, mean length"));
  EXPECT_THAT(r.out, HasSubstr("joined to earlier ones after a rest, landing, take-off"));
  EXPECT_THAT(r.err, HasSubstr("track: 1200 of 1200 frames (100%)"));
  EXPECT_THAT(ReadTextFile(fs::path(tracks.string() + ".options.toml")), HasSubstr("max_gap = 20"));
  EXPECT_THAT(ReadTextFile(fs::path(tracks.string() + ".options.toml")),
              HasSubstr("flight_gap = 100"));

  const MotSequence gt =
      ReadMotFile(sim / "truth" / "gt_mot3d.txt", MotFormat::kMot3d, MotRole::kGroundTruth);
  const MotSequence pred = ReadMotFile(mot, MotFormat::kMot3d, MotRole::kPrediction);
  MotMatchOptions match;
  match.dist = 0.1;
  const MotMetrics m = EvaluateMot(gt, pred, match);
  // Measured on this scene with the default options: MOTA 0.9856, IDF1 0.9025, HOTA 0.8311
  // (15 birds, 30 s; without the rest joiner 0.9903, 0.9018, 0.8356; before --max-gap 20
  // --join-distance 0.2: 0.9966, 0.9028, 0.8380). The margins allow for a different but
  // sane tuning.
  EXPECT_GT(m.mota, 0.97);
  EXPECT_GT(m.idf1, 0.85);
  EXPECT_GT(m.hota, 0.75);

  // tracks.csv reads back as what the MOT file holds.
  const TracksFile file = ReadTracks(tracks);
  long rows = 0;
  for (const Track& t : file.tracks) rows += static_cast<long>(t.points.size());
  EXPECT_EQ(rows, static_cast<long>(pred.detections.size()));
  EXPECT_EQ(file.fps, 40);

  // The same input gives the same bytes.
  const fs::path again = dir / "again.csv";
  r = RunAviary(dir,
                fmt::format("track --candidates '{}' --out '{}'", cands.string(), again.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(ReadTextFile(again), ReadTextFile(tracks));

  // The social stage reads the same file once identities are added (bird_id, id_prob).
  std::string text = ReadTextFile(tracks), labelled;
  std::size_t pos = 0;
  int line = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    std::string l = text.substr(pos, nl - pos);
    if (line == 1) l += ",bird_id,id_prob";
    if (line > 1 && l[0] != '#') {
      const std::size_t c1 = l.find(','), c2 = l.find(',', c1 + 1), c3 = l.find(',', c2 + 1);
      const std::string track_id = l.substr(c2 + 1, c3 - c2 - 1);
      l.append(",").append(track_id).append(",0.9");  // bird_id = track_id
    }
    labelled += l + "\n";
    pos = nl + 1;
    ++line;
  }
  WriteFileAtomically(dir / "labelled.csv", labelled);
  EXPECT_EQ(ReadTracks(dir / "labelled.csv").tracks.size(), file.tracks.size());
  const auto periods = StationaryPeriodsFromTracks(dir / "labelled.csv", 40, {});
  EXPECT_GT(periods.size(), 5u);  // 15 birds perch most of the time
}

TEST(TrackCli, TracksOfWeakPointsAreDroppedWithMaxWeakShare) {
  testing::TempDir dir;
  const fs::path sim = dir / "sim", cands = dir / "candidates.csv";
  RunResult r = RunAviary(
      dir, fmt::format("simulate --seed 2 --duration 10 --no-render --out '{}'", sim.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  std::vector<CandidateFrame> frames =
      testing::CandidatesFromTruth(sim / "truth" / "trajectories.csv", {});
  // A crossing of two birds' rays that stays where it is (two perched birds): a candidate
  // of weak points only, on every frame, far from every bird.
  for (auto& f : frames) {
    Candidate ghost;
    ghost.position_in_world = Eigen::Vector3d(3.0, 1.2, 1.0);
    ghost.n_points = 40;
    ghost.weak_points = 40;
    ghost.extent = Eigen::Vector3d(0.05, 0.05, 0.05);
    f.candidates.push_back(ghost);
  }
  WriteCandidates(cands, frames);
  const auto tracks_of = [&](const std::string& extra, std::string* out) {
    const fs::path t = dir / "t.csv";
    RunResult run = RunAviary(dir, fmt::format("track --candidates '{}' --out '{}' {}",
                                               cands.string(), t.string(), extra));
    EXPECT_EQ(run.status, 0) << run.err;
    *out = run.out;
    return ReadTracks(t).tracks;
  };
  const auto near_ghost = [](const std::vector<Track>& tracks) {
    int n = 0;
    for (const Track& t : tracks) {
      n += (t.points.front().position - Eigen::Vector3d(3.0, 1.2, 1.0)).norm() < 0.05;
    }
    return n;
  };
  std::string out;
  const auto all = tracks_of("--max-weak-share 1", &out);  // every track kept
  EXPECT_EQ(near_ghost(all), 1);
  EXPECT_THAT(out, ::testing::Not(HasSubstr("weak tracks dropped")));
  const auto kept = tracks_of("--max-weak-share 0.5", &out);
  EXPECT_EQ(near_ghost(kept), 0);
  EXPECT_EQ(kept.size() + 1, all.size());  // the birds' tracks (no weak point) all stay
  EXPECT_THAT(out, HasSubstr("1 weak tracks dropped (--max-weak-share)"));
  // The default, 0.9, drops the ghost (all its points weak) too.
  EXPECT_EQ(near_ghost(tracks_of("", &out)), 0);
  EXPECT_THAT(out, HasSubstr("1 weak tracks dropped (--max-weak-share)"));
}

TEST(TrackCli, BadInputIsRefusedAndNothingWritten) {
  testing::TempDir dir;
  const fs::path out = dir / "tracks.csv";
  const auto run = [&](const std::string& candidates_text, const std::string& extra) {
    WriteFileAtomically(dir / "c.csv", candidates_text);
    return RunAviary(dir, fmt::format("track --candidates '{}' --out '{}' {}",
                                      (dir / "c.csv").string(), out.string(), extra));
  };
  const std::string head =
      "# aviary-candidates 1 frames 0 2\nframe,x,y,z,n_points,extent_x,extent_y,extent_z\n";
  RunResult r = run("", "");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("empty file"));
  r = run(head + "1,1,1,1,5,0,0,0\n0,1,1,1,5,0,0,0\n# end\n", "");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("frames must be in order"));
  r = run(head + "1,1,nan,1,5,0,0,0\n# end\n", "");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("c.csv:3: field 'y' is 'nan'"));
  r = run(head + "1,1,1,1,5,0,0,0\n# end\n", "--link-distance -0.1");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--link-distance must be in (0, 100]"));
  r = run(head + "1,1,1,1,5,0,0,0\n# end\n", "--fps 0");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--fps"));
  EXPECT_FALSE(fs::exists(out));
  // A valid file with too little in it: an empty tracks file, not an error.
  r = run(head + "1,1,1,1,5,0,0,0\n# end\n", "");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("0 tracks over 3 frames"));
  EXPECT_TRUE(ReadTracks(out).tracks.empty());
}

}  // namespace
}  // namespace aviary
