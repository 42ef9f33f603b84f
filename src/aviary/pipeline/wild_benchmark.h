// `aviary wild benchmark`: the paper's WILD protocol run end to end (DESIGN §4 wild, docs/wild.md).
// The recording is detected and reconstructed once (candidates shared by every sequence); then
// for every motion sequence the tracker runs on the sequence's frames only (weak tracks
// dropped, departures spliced, rests joined, twins followed, ends extended:
// track/departures.h), the
// hypothesis nearest the target's start (its body centre, the midpoint of head and tail:
// candidates are body centres) at the first frame is taken,
// and its position at the last frame (its last position when it ends earlier) is the
// predicted end point, scored by EvaluateWild. With
// the oracle, every leaf of the join tree rooted at that hypothesis is a prediction and the
// nearest to the true end counts (the paper's "oracle matching through ambiguities").
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "aviary/reconstruct/candidates.h"
#include "aviary/track/departures.h"
#include "aviary/track/track.h"
#include "aviary/wild/dataset.h"
#include "aviary/wild/evaluate.h"
#include "aviary/wild/mot_io.h"

namespace aviary {

// Why a sequence failed (its prediction is farther than `failure_distance` from the end),
// found with the simulator's frame-level truth (truth/gt_mot3d.txt); the paper's failure
// catalogue. Rules in docs/wild.md.
enum class WildFailure {
  kNone,             // within failure_distance
  kNoHypothesis,     // no track at the first frame at all
  kMissedAtStart,    // no hypothesis within match_distance of the target at the first frame
  kIdentitySwitch,   // the hypothesis ends on another bird
  kMergedClouds,     // ... after sharing a candidate with another bird (one cloud, two birds)
  kGhost,            // the hypothesis ends near no bird
  kLost,             // the hypothesis ends early near the target (detections stopped)
  kOther,
};
const char* ToString(WildFailure failure);

struct WildBenchmarkOptions {
  TrackerOptions tracker;
  // Applied to each sequence's tracks before the hypothesis is chosen (track/departures.h).
  DepartureOptions departures;
  // Then rests joined, then tracks that end near the sequence's last frame followed forward
  // to it (track/departures.h: JoinRests, ExtendEnds).
  RestOptions rests;
  TwinOptions twins;  // after the rests, before the ends (FollowTwins)
  EndOptions ends;
  double merge_distance = 0;  // MergeNearbyCandidates before tracking; 0: none
  bool oracle = false;
  // Failure analysis (only with truth): a sequence fails beyond failure_distance; the
  // hypothesis "is on" a bird within match_distance of it.
  double failure_distance = 0.5;
  double match_distance = 0.15;
  // When set: every sequence's tracks are written to <dir>/seq_<seq_id>_tracks.csv (the
  // directory must exist), to inspect failures.
  std::filesystem::path tracks_dir;
};

struct WildBenchmarkSequence {
  long seq_id = 0;
  long length = 0;
  bool predicted = false;
  Eigen::Vector3d prediction = Eigen::Vector3d::Zero();
  double start_distance = 0;  // hypothesis to target's body centre at the first frame
  double distance = 0;        // prediction to true end head (infinity without a prediction)
  WildFailure failure = WildFailure::kNone;
};

struct WildBenchmarkResult {
  WildEvalResult eval;
  std::vector<WildBenchmarkSequence> sequences;  // the motion sequences, in dataset order
  bool analysed = false;                         // failure analysis done (truth available)
  std::map<WildFailure, long> failures;          // counts, by category (analysed only)
  std::map<WildFailure, std::array<long, 3>> failures_by_bin;
};

// `candidates`: consecutive frames covering every motion sequence of `dataset` (candidates of
// frames outside are ignored). `truth`: frame-level ground truth (may be null: no failure
// analysis). InputError when a sequence's frames are not covered.
WildBenchmarkResult RunWildBenchmark(const WildDataset& dataset,
                                     const std::vector<CandidateFrame>& candidates,
                                     const WildBenchmarkOptions& options,
                                     const MotSequence* truth = nullptr);

// The failure catalogue as a table: category, count, share of failures, counts per length bin.
std::string FormatWildFailures(const WildBenchmarkResult& result);

}  // namespace aviary
