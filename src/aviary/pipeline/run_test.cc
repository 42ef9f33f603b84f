// End-to-end tests of the pipeline on a tiny simulated scene: `RunPipeline` (detect ->
// reconstruct -> track, streaming) and the WILD benchmark protocol.
#include "aviary/pipeline/run.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <nlohmann/json.hpp>

#include "aviary/detect/box_segmenter.h"
#include "aviary/detect/masks.h"
#include "aviary/geometry/occluders.h"
#include "aviary/pipeline/wild_benchmark.h"
#include "aviary/reconstruct/candidates.h"
#include "aviary/reconstruct/truth_detections.h"
#include "aviary/sim/simulate.h"
#include "aviary/track/tracks_io.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/testing.h"
#include "aviary/wild/mot_io.h"

namespace aviary {
namespace {

using testing::ErrorOf;
using testing::TempDir;
namespace fs = std::filesystem;

// 6 s of the reference aviary at 320x200, FFV1 (exact, so that runs compare byte for byte).
// Made once for the whole test binary.
const fs::path& Scene() {
  static TempDir dir;
  static const fs::path scene = [] {
    SimulateOptions o;
    o.seed = 3;
    o.duration_s = 6;
    o.width = 320;
    o.height = 200;
    o.codec = "ffv1";
    o.out = dir.path() / "scene";
    RunSimulation(o, "");
    return o.out;
  }();
  return scene;
}

// 120 s without videos: enough motion sequences for the WILD protocol.
const fs::path& LongScene() {
  static TempDir dir;
  static const fs::path scene = [] {
    SimulateOptions o;
    o.seed = 4;
    o.duration_s = 120;
    o.no_render = true;
    o.out = dir.path() / "long";
    RunSimulation(o, "");
    return o.out;
  }();
  return scene;
}

RunOptions SmallSceneOptions() {
  RunOptions o;
  o.detect.motion.open_size = 0;  // birds are small at 320x200 (docs/detect.md)
  o.detect.motion.preroll = 40;
  o.start = 40;
  o.frames = 120;
  return o;
}

TEST(RunPipeline, WritesEveryOutputAndTheSameBytesAtOneAndTwoThreads) {
  const WildDataset dataset = WildDataset::Open(Scene());
  TempDir out;
  RunSummary one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = RunPipeline(dataset.recording(), dataset.rig(), SmallSceneOptions(), out / "one");
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = RunPipeline(dataset.recording(), dataset.rig(), SmallSceneOptions(), out / "two");
  }
  EXPECT_EQ(one.frames, 120);
  EXPECT_EQ(one.preroll, 40);
  EXPECT_GT(one.masks, 0);
  for (const char* name : {"detections.rle", "candidates.csv", "tracks.csv", "tracks_mot3d.txt"}) {
    EXPECT_EQ(ReadTextFile(out / "one" / name), ReadTextFile(out / "two" / name)) << name;
  }
  // The files read back with their own readers, and agree with the summary.
  const std::vector<CandidateFrame> candidates = ReadCandidates(out / "one" / "candidates.csv");
  ASSERT_EQ(candidates.size(), 120u);
  EXPECT_EQ(candidates.front().frame, frame_t(40));
  long n = 0;
  for (const auto& c : candidates) n += static_cast<long>(c.candidates.size());
  EXPECT_EQ(n, one.candidates);
  EXPECT_EQ(static_cast<long>(ReadTracks(out / "one" / "tracks.csv").tracks.size()), one.tracks);
  const MotSequence mot =
      ReadMotFile(out / "one" / "tracks_mot3d.txt", MotFormat::kMot3d, MotRole::kPrediction);
  EXPECT_EQ(static_cast<long>(mot.detections.size()), one.track_points);
  const auto summary = nlohmann::json::parse(ReadTextFile(out / "one" / "summary.json"));
  EXPECT_EQ(summary["frames"], 120);
  EXPECT_GT(summary["seconds"]["decode"].get<double>(), 0);
}

// With a CNN run on every 10th frame, the summary counts its runs (120 frames, every view) and
// the reused masks the stale-mask rule dropped (none: this CNN's mask is a patch of the
// static background, whose pixels do not change).
TEST(RunPipeline, TheSummaryCountsTheCnnRunsAndTheStaleMasksDropped) {
  const WildDataset dataset = WildDataset::Open(Scene());
  TempDir out;
  RunOptions o = SmallSceneOptions();
  o.detect.segmenter = [] {
    return std::make_unique<BoxSegmenter>(std::vector{cv::Rect(0, 0, 4, 4)});
  };
  o.detect.cnn_every = 10;
  o.detect.cnn_drop_change = 10;
  o.detect.cnn_drop_max_motion = 0.3;
  const RunSummary s = RunPipeline(dataset.recording(), dataset.rig(), o, out / "r");
  const long views = static_cast<long>(dataset.rig().cameras().size());
  EXPECT_EQ(s.cnn_runs, 12 * views);
  EXPECT_EQ(s.cnn_stale, 0);
  EXPECT_EQ(s.segmenter, "boxes");
  const auto summary = nlohmann::json::parse(ReadTextFile(out / "r" / "summary.json"));
  EXPECT_EQ(summary["cnn_runs"], 12 * views);
  EXPECT_EQ(summary["cnn_stale"], 0);
}

// With occluders, the summary counts the CNN masks the 3D stage left out on their
// silhouettes: here a post 30 cm in front of every camera covers the CNN's 4x4 box at the
// image centre, so every CNN mask of the detections is left out, and none without the file.
TEST(RunPipeline, TheSummaryCountsTheCnnMasksLeftOutOnTheOccluders) {
  const WildDataset dataset = WildDataset::Open(Scene());
  TempDir out;
  const Camera& first = dataset.rig().cameras().front();
  const cv::Rect box(first.width() / 2 - 2, first.height() / 2 - 2, 4, 4);
  Occluders posts;
  for (const Camera& c : dataset.rig().cameras()) {
    const auto ray = c.Unproject(Eigen::Vector2d(box.x + 2, box.y + 2));
    ASSERT_TRUE(ray.has_value());
    const Eigen::Vector3d at = ray->origin + 0.3 * ray->direction;
    posts.capsules.push_back(
        {at - Eigen::Vector3d(0, 0, 0.02), at + Eigen::Vector3d(0, 0, 0.02), 0.05});
  }
  WriteOccluders(out / "posts.toml", posts);
  RunOptions o = SmallSceneOptions();
  o.frames = 40;
  o.detect.segmenter = [box] { return std::make_unique<BoxSegmenter>(std::vector{box}); };
  o.detect.cnn_every = 10;
  const RunSummary without = RunPipeline(dataset.recording(), dataset.rig(), o, out / "a");
  EXPECT_EQ(without.cnn_masks_on_occluders, 0);
  o.reconstruct.occluders = (out / "posts.toml").string();
  const RunSummary with = RunPipeline(dataset.recording(), dataset.rig(), o, out / "b");
  // Every CNN mask the 3D stage saw: those of the detections written (after the fusion).
  long cnn = 0;
  DetectionsReader reader(out / "b" / "detections.rle");
  DetectionFrame frame;
  while (reader.Read(&frame)) {
    for (const auto& view : frame.views) {
      for (const auto& mask : view) cnn += mask.source == InstanceMask::kCnn;
    }
  }
  EXPECT_GT(cnn, 0);
  EXPECT_EQ(with.cnn_masks_on_occluders, cnn);
  const auto summary = nlohmann::json::parse(ReadTextFile(out / "b" / "summary.json"));
  EXPECT_EQ(summary["cnn_masks_on_occluders"], cnn);
}

TEST(RunPipeline, FromDetectionsGivesTheSameCandidatesAsFromTheRecording) {
  const WildDataset dataset = WildDataset::Open(Scene());
  TempDir out;
  RunPipeline(dataset.recording(), dataset.rig(), SmallSceneOptions(), out / "a");
  RunOptions o = SmallSceneOptions();
  o.detections = out / "a" / "detections.rle";
  const RunSummary s = RunFromDetections(dataset.rig(), o, dataset.fps(), out / "b");
  EXPECT_EQ(s.frames, 120);
  EXPECT_EQ(ReadTextFile(out / "a" / "candidates.csv"), ReadTextFile(out / "b" / "candidates.csv"));
  EXPECT_EQ(ReadTextFile(out / "a" / "tracks.csv"), ReadTextFile(out / "b" / "tracks.csv"));
  EXPECT_FALSE(fs::exists(out / "b" / "detections.rle"));
}

TEST(RunPipeline, BadInputNamesWhatIsWrongAndWritesNothing) {
  const WildDataset dataset = WildDataset::Open(Scene());
  TempDir out;
  // A calibration without one of the recording's cameras.
  std::vector<Camera> cameras = dataset.rig().cameras();
  const std::string dropped = cameras.back().name();
  cameras.pop_back();
  EXPECT_NE(ErrorOf([&] {
              RunPipeline(dataset.recording(), Rig(cameras), SmallSceneOptions(), out / "x");
            }).find(dropped),
            std::string::npos);
  EXPECT_FALSE(fs::exists(out / "x"));
  RunOptions o = SmallSceneOptions();
  o.frames = 100000;
  EXPECT_NE(ErrorOf([&] { RunPipeline(dataset.recording(), dataset.rig(), o, out / "x"); })
                .find("--frames 100000"),
            std::string::npos);
  o = SmallSceneOptions();
  o.detect.use_motion = false;
  EXPECT_NE(ErrorOf([&] { RunPipeline(dataset.recording(), dataset.rig(), o, out / "x"); })
                .find("--no-motion needs --model"),
            std::string::npos);
  o = SmallSceneOptions();
  o.tracker.link_distance = -1;
  EXPECT_NE(ErrorOf([&] { RunPipeline(dataset.recording(), dataset.rig(), o, out / "x"); }),
            "(no error)");
  EXPECT_FALSE(fs::exists(out / "x"));
  // An output directory that holds something is never touched.
  fs::create_directories(out / "full");
  WriteFileAtomically(out / "full" / "keep.txt", "mine");
  EXPECT_NE(ErrorOf([&] {
              RunPipeline(dataset.recording(), dataset.rig(), SmallSceneOptions(), out / "full");
            }),
            "(no error)");
  EXPECT_EQ(ReadTextFile(out / "full" / "keep.txt"), "mine");
}

// The WILD protocol with perfect candidates (the truth's body centres): the tracker must
// follow almost every target from take-off to landing. The prediction is a body centre and
// the truth an end head, about 8 cm apart, so AC0.3 is the measure here, not AC0.1.
TEST(WildBenchmark, PerfectCandidatesAreFollowedToTheirLanding) {
  const WildDataset dataset = WildDataset::Open(LongScene());
  const MotSequence truth = ReadMotFile(LongScene() / "truth" / "gt_mot3d.txt",
                                        MotFormat::kMot3d, MotRole::kGroundTruth);
  std::vector<CandidateFrame> frames(dataset.frames());
  for (long f = 0; f < dataset.frames(); ++f) frames[f].frame = frame_t(f);
  for (const auto& d : truth.detections) {
    frames[d.frame.value()].candidates.push_back({d.position_in_world, 100, {0.1, 0.1, 0.1}});
  }
  WildBenchmarkOptions options;
  const WildBenchmarkResult result = RunWildBenchmark(dataset, frames, options, &truth);
  ASSERT_GE(result.eval.overall.count, 20);
  EXPECT_EQ(result.eval.missing, 0);
  // Measured: AC0.3 = 1.00 and no failure (seed 4, 120 s); the same on seed 1's 5 minutes.
  EXPECT_GE(result.eval.overall.Accuracy(1), 0.95);
  EXPECT_TRUE(result.analysed);
  long failures = 0;
  for (const auto& [f, n] : result.failures) failures += n;
  EXPECT_LE(failures, 1);

  // Every candidate moved 0.6 m along x: hypotheses follow the birds 0.6 m off, so (but for a
  // chance landing near another bird) nothing is within 0.3 m, and every failure is put in a
  // category, nearly all "target missed at the first frame".
  std::vector<CandidateFrame> shifted = frames;
  for (auto& f : shifted) {
    for (auto& c : f.candidates) c.position_in_world.x() += 0.6;
  }
  const WildBenchmarkResult off = RunWildBenchmark(dataset, shifted, options, &truth);
  EXPECT_LE(off.eval.overall.Accuracy(1), 0.1);
  EXPECT_EQ(off.failures.count(WildFailure::kNone), 0u);
  EXPECT_GE(off.failures.at(WildFailure::kMissedAtStart), off.eval.overall.count * 8 / 10);

  // A candidate list that does not cover the sequences is refused, naming one.
  const std::vector<CandidateFrame> short_frames(frames.begin(), frames.begin() + 10);
  EXPECT_NE(ErrorOf([&] { RunWildBenchmark(dataset, short_frames, options, &truth); })
                .find("is not covered by the candidates"),
            std::string::npos);
}

}  // namespace
}  // namespace aviary
