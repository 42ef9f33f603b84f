#include "aviary/sim/simulate.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "aviary/calib/calibration_io.h"
#include "aviary/geometry/occluders.h"
#include "aviary/io/recording.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/csv.h"
#include "aviary/util/error.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

SimulateOptions Small(const fs::path& out) {
  SimulateOptions o;
  o.out = out;
  o.duration_s = 30;
  o.no_render = true;
  o.seed = 11;
  return o;
}

TEST(Simulate, WritesADatasetWithTruthAndIsReproducible) {
  testing::TempDir dir;
  const SimulateSummary s = RunSimulation(Small(dir / "a"), "# options\n");
  EXPECT_EQ(s.frames, 1200);
  EXPECT_EQ(s.birds, 15);
  for (const char* name : {"dataset.toml", "calibration.toml", "occluders.toml", "sequences.csv", "songs.csv",
                           "birds.csv", "options.toml", "truth/trajectories.csv",
                           "truth/social.json", "truth/gt_mot3d.txt"}) {
    EXPECT_TRUE(fs::exists(dir / "a" / name)) << name;
  }
  EXPECT_FALSE(fs::exists(dir / "a" / "calibration_noisy.toml"));
  const auto sequences = ReadSequences(dir / "a" / "sequences.csv");
  EXPECT_EQ(static_cast<long>(sequences.size()), s.stationary_sequences + s.motion_sequences);
  const auto birds = ReadBirds(dir / "a" / "birds.csv");
  ASSERT_EQ(birds.size(), 15u);
  int males = 0;
  for (const auto& b : birds) males += b.sex == Sex::kMale;
  EXPECT_EQ(males, 6);
  const Rig rig = ReadCalibration(dir / "a" / "calibration.toml");
  ASSERT_EQ(rig.size(), 8u);
  EXPECT_EQ(rig.cameras()[0].intrinsics().width, 960);
  // The reference aviary's 6 poles, 12 central and 8 side perches, 2 trays.
  const Occluders occluders = ReadOccluders(dir / "a" / "occluders.toml");
  EXPECT_EQ(occluders.capsules.size(), 6u + 12u + 8u);
  EXPECT_EQ(occluders.boxes.size(), 2u);
  int poles = 0;
  for (const auto& c : occluders.capsules) {
    if (c.a.z() == 0 && c.b.z() == 2.4) {
      ++poles;
      EXPECT_DOUBLE_EQ(c.radius, 0.03);
    }
  }
  EXPECT_EQ(poles, 6);

  // Every bird in every frame, with a known state.
  CsvReader csv(dir / "a" / "truth" / "trajectories.csv", {"frame", "bird_id", "state"});
  long rows = 0;
  const int state = csv.Column("state");
  while (csv.Next()) {
    const auto st = csv.Text(state);
    ASSERT_TRUE(st == "perched" || st == "flying" || st == "hopping" || st == "floor") << st;
    ++rows;
  }
  EXPECT_EQ(rows, 1200 * 15);

  // Same seed, same bytes.
  RunSimulation(Small(dir / "b"), "# options\n");
  for (const char* name : {"sequences.csv", "songs.csv", "truth/trajectories.csv",
                           "truth/social.json", "calibration.toml", "occluders.toml"}) {
    EXPECT_EQ(ReadTextFile(dir / "a" / name), ReadTextFile(dir / "b" / name)) << name;
  }
}

TEST(Simulate, ResolutionScalesTheIntrinsicsAndNoiseWritesASecondCalibration) {
  testing::TempDir dir;
  SimulateOptions o = Small(dir / "n");
  o.width = 480;
  o.height = 300;
  o.calibration_noise.rotation_deg = 0.2;
  o.calibration_noise.translation_m = 0.01;
  RunSimulation(o, "");
  const Rig truth = ReadCalibration(dir / "n" / "calibration.toml");
  const Rig noisy = ReadCalibration(dir / "n" / "calibration_noisy.toml");
  // A 48 degree field of view at 480 px: fx = 240 / tan(24 deg).
  EXPECT_NEAR(truth.cameras()[0].intrinsics().fx, 240 / std::tan(24 * M_PI / 180), 1e-9);
  double moved = 0;
  for (std::size_t c = 0; c < 8; ++c) {
    moved = std::max(moved, (truth.cameras()[c].CentreInWorld() - noisy.cameras()[c].CentreInWorld()).norm());
  }
  EXPECT_GT(moved, 1e-3);
  EXPECT_LT(moved, 0.1);
}

TEST(Simulate, RefusesToOverwriteAndLeavesNothingOnError) {
  testing::TempDir dir;
  fs::create_directory(dir / "full");
  WriteFileAtomically(dir / "full" / "keep.txt", "precious");
  try {
    RunSimulation(Small(dir / "full"), "");
    ADD_FAILURE() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("already exists and is not empty"));
  }
  EXPECT_EQ(ReadTextFile(dir / "full" / "keep.txt"), "precious");

  SimulateOptions o = Small(dir / "bad");
  o.birds = 40;
  EXPECT_THROW(RunSimulation(o, ""), InputError);
  o = Small(dir / "bad");
  o.duration_s = -1;
  EXPECT_THROW(RunSimulation(o, ""), InputError);
  o = Small(dir / "bad");
  o.trajectories = dir / "missing.csv";
  EXPECT_THROW(RunSimulation(o, ""), InputError);
  EXPECT_FALSE(fs::exists(dir / "bad"));
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path().filename().string().find(".bad.tmp"), std::string::npos)
        << "temporary directory left behind: " << entry.path();
  }
}

// The real jackdaw flock of Ling et al. 2019 (56 birds at 60 Hz) drives the birds.
TEST(Simulate, JackdawTrajectoriesDriveTheBirds) {
  testing::TempDir dir;
  SimulateOptions o = Small(dir / "j");
  o.trajectories = testing::SharedDataDir() / "jackdaw-ling2019" / "transit_05_tracks_filt.csv";
  o.duration_s = 3600;
  // Without --fit-volume, trajectories outside the aviary are refused with the line.
  try {
    RunSimulation(o, "");
    ADD_FAILURE() << "expected the jackdaw field coordinates to lie outside the aviary";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--fit-volume"));
  }
  o.external.fit_volume = true;
  const SimulateSummary s = RunSimulation(o, "");
  EXPECT_EQ(s.birds, 56);
  EXPECT_GT(s.motion_sequences, 40);  // one per bird and stretch of presence
  CsvReader csv(dir / "j" / "truth" / "trajectories.csv", {"head_x", "head_y", "head_z"});
  long rows = 0;
  while (csv.Next()) {
    for (const char* c : {"head_x", "head_y", "head_z"}) {
      const double v = csv.Double(csv.Column(c));
      ASSERT_GE(v, 0.0);
      ASSERT_LE(v, 6.0);
    }
    ++rows;
  }
  // 8903 samples at 60 Hz resampled to 40 Hz: about two thirds as many rows (each bird's
  // first and last sample bound its presence).
  EXPECT_NEAR(rows, 8903 * 40.0 / 60.0, 0.05 * 8903 * 40.0 / 60.0);
  const auto birds = ReadBirds(dir / "j" / "birds.csv");
  EXPECT_EQ(birds.size(), 56u);
}

}  // namespace
}  // namespace aviary

namespace aviary {
namespace {

// The whole thing with videos, tiny: a recording the WILD loader opens, with instance maps,
// and byte-identical lossless videos from two runs.
TEST(Simulate, RendersARecordingTheLoaderOpensAndIsByteIdenticalTwice) {
  testing::TempDir dir;
  SimulateOptions o = Small(dir / "r1");
  o.no_render = false;
  o.codec = "ffv1";
  o.duration_s = 0.5;
  o.width = 96;
  o.height = 60;
  o.threads = 2;
  const SimulateSummary s = RunSimulation(o, "");
  EXPECT_TRUE(s.rendered);
  const Recording recording = Recording::Open(dir / "r1" / "recording");
  ASSERT_EQ(recording.cameras().size(), 8u);
  EXPECT_EQ(recording.cameras()[0].width, 96);
  EXPECT_EQ(recording.common_frame_count(), 20);
  EXPECT_TRUE(fs::exists(dir / "r1" / "truth" / "instances" / "cam0.inst"));
  EXPECT_NE(ReadTextFile(dir / "r1" / "dataset.toml").find("recording = \"recording\""),
            std::string::npos);
  o.out = dir / "r2";
  o.threads = 1;
  RunSimulation(o, "");
  for (const char* name : {"recording/cam0.mkv", "recording/cam5.mkv", "truth/instances/cam3.inst",
                           "truth/trajectories.csv"}) {
    EXPECT_EQ(ReadTextFile(dir / "r1" / name), ReadTextFile(dir / "r2" / name)) << name;
  }
}

}  // namespace
}  // namespace aviary
