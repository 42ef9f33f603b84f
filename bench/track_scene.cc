// The tracker on a simulated scene, as docs/track.md reports it. Makes candidates from the
// scene's truth (body centres + noise, misses, ghosts: testing::CandidatesFromTruth), writes
// them for `aviary track`, and runs the WILD protocol on every motion sequence: the tracker on
// the sequence's frames only (TrackCandidates, then ApplySequenceRules), the hypothesis nearest
// the start head at the first frame, its position at the last frame (WildEndPoint); and the
// oracle (the leaf of the sequence's tracklet tree nearest the true end). Prints both tables.
//   track_scene SIM_DIR OUT_DIR [NOISE_M MISS_RATE GHOSTS_PER_FRAME SEED]
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "aviary/cli/track_testing.h"
#include "aviary/track/departures.h"
#include "aviary/track/oracle.h"
#include "aviary/track/track.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"
#include "aviary/wild/dataset.h"
#include "aviary/wild/evaluate.h"

int main(int argc, char** argv) {
  using namespace aviary;
  namespace fs = std::filesystem;
  if (argc < 3) {
    std::fprintf(stderr, "usage: track_scene SIM_DIR OUT_DIR [NOISE_M MISS GHOSTS SEED]\n");
    return 2;
  }
  try {
    const fs::path sim = argv[1], out = argv[2];
    testing::TruthCandidatesOptions o;
    if (argc > 3) o.noise_m = std::atof(argv[3]);
    if (argc > 4) o.miss_rate = std::atof(argv[4]);
    if (argc > 5) o.ghosts_per_frame = std::atof(argv[5]);
    if (argc > 6) o.seed = static_cast<unsigned>(std::atoi(argv[6]));
    fs::create_directories(out);
    const auto frames = testing::CandidatesFromTruth(sim / "truth" / "trajectories.csv", o);
    WriteCandidates(out / "candidates.csv", frames);
    fmt::print("candidates: {} frames, noise {} m, misses {}, ghosts {} a frame, seed {} -> {}\n",
               frames.size(), o.noise_m, o.miss_rate, o.ghosts_per_frame, o.seed,
               (out / "candidates.csv").string());

    const WildDataset dataset = WildDataset::Open(sim);
    const TrackerOptions options;
    std::vector<WildPrediction> tracked, oracle;
    std::string tracked_csv = "seq_id,x,y,z\n", oracle_csv = "seq_id,x,y,z\n";
    const long first = frames.front().frame.value();
    const auto started = std::chrono::steady_clock::now();
    long tracked_frames = 0;
    for (std::size_t i = 0; i < dataset.motion_count(); ++i) {
      const WildSequence& s = dataset.motion(i);
      const std::vector<CandidateFrame> slice(frames.begin() + (s.start_frame.value() - first),
                                              frames.begin() + (s.end_frame.value() - first) + 1);
      tracked_frames += static_cast<long>(slice.size());
      // As `aviary wild benchmark` does, with its default rules (track/departures.h).
      const auto tracks =
          ApplySequenceRules(TrackCandidates(slice, options), slice, options, DepartureOptions{},
                             RestOptions{}, TwinOptions{}, EndOptions{});
      if (const auto end = WildEndPoint(tracks, s.start_frame, s.start_head, s.end_frame)) {
        tracked.push_back({s.seq_id, *end, ""});
        tracked_csv += fmt::format("{},{},{},{}\n", s.seq_id, end->x(), end->y(), end->z());
      }
      const auto leaves =
          OracleForest::Build(slice, options).Leaves(s.start_frame, s.start_head, s.end_frame);
      const Eigen::Vector3d* best = nullptr;
      for (const auto& leaf : leaves) {
        if (!best || (leaf - s.end_head).norm() < (*best - s.end_head).norm()) best = &leaf;
      }
      if (best) {
        oracle.push_back({s.seq_id, *best, ""});
        oracle_csv += fmt::format("{},{},{},{}\n", s.seq_id, best->x(), best->y(), best->z());
      }
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    WriteFileAtomically(out / "wild_predictions.csv", tracked_csv);
    WriteFileAtomically(out / "wild_oracle_predictions.csv", oracle_csv);
    fmt::print(
        "WILD protocol: {} motion sequences ({} frames tracked, tracker + oracle in "
        "{:.2f} s)\n",
        dataset.motion_count(), tracked_frames, seconds);
    fmt::print("tracker (predictions in {}):\n{}", (out / "wild_predictions.csv").string(),
               FormatWildTable(EvaluateWild(dataset, tracked)));
    fmt::print("oracle (any leaf; nearest leaf in {}):\n{}",
               (out / "wild_oracle_predictions.csv").string(),
               FormatWildTable(EvaluateWild(dataset, oracle)));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "track_scene: %s\n", e.what());
    return 2;
  }
  return 0;
}
