// `aviary eval candidates`: 3D candidates (candidates.csv) scored against a simulated
// dataset's truth: the birds' body centres (midpoint of head and tail in
// truth/trajectories.csv) and, to know which birds could be reconstructed at all, the
// truth instance maps (truth/instances/*.inst). Definitions in docs/reconstruct.md.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace aviary {

struct CandidateEvalOptions {
  // A bird counts as seen by a view when it has at least this many visible pixels there;
  // it is scored when at least `min_views` views see it.
  int min_pixels = 20;
  int min_views = 2;
  // A candidate farther than this from every bird present (seen or not) is a ghost; a
  // candidate that is the nearest candidate of two or more scored birds, each within this,
  // is a merge; a candidate within this of a present bird that is the nearest candidate of
  // no present bird (each bird near it has a nearer one) is a duplicate (metres).
  double match_radius = 0.1;
  void Check() const;
};

struct RecallCounts {
  long birds = 0;           // scored bird-frames
  long within_005 = 0;      // with a candidate within 0.05 m of the body centre
  long within_010 = 0;      // within 0.1 m
  double recall_005() const { return birds ? double(within_005) / birds : 0; }
  double recall_010() const { return birds ? double(within_010) / birds : 0; }
};

// One bird over the frames where it is scored: where in a scene the recall is lost.
struct BirdRecall {
  RecallCounts counts;
  long views_seeing = 0;  // summed over its scored frames (mean = views_seeing / birds)
  long perched = 0;       // of its scored frames, those where it is perched (hopping, floor)
};

struct CandidateEvalReport {
  long frames = 0;
  long candidates = 0;
  long ghosts = 0;
  long merges = 0;
  // A second candidate at a bird (a piece of its cloud, or a cloud between two neighbours):
  // neither a ghost nor a merge, but a second track for the tracker.
  long duplicates = 0;
  RecallCounts all, perched, flying;  // perched: perched, hopping or floor
  std::vector<BirdRecall> per_bird;    // by bird id (birds never scored: all counts 0)
  double ghosts_per_frame() const { return frames ? double(ghosts) / frames : 0; }
  double merges_per_frame() const { return frames ? double(merges) / frames : 0; }
  double duplicates_per_frame() const { return frames ? double(duplicates) / frames : 0; }
};

// Every frame of the candidates file must be in the truth (InputError otherwise, naming the
// file), as must truth/trajectories.csv and truth/instances.
CandidateEvalReport EvaluateCandidates(const std::filesystem::path& dataset,
                                       const std::filesystem::path& candidates,
                                       const CandidateEvalOptions& options);

// The figures; with `per_bird`, one row per scored bird after them.
std::string CandidateEvalTable(const CandidateEvalReport& report, bool per_bird = false);
// {"recall_0.05", "recall_0.1", "ghosts_per_frame", "merges_per_frame",
//  "duplicates_per_frame", "frames", ...,
//  "perched": {...}, "flying": {...}, "per_bird": [{"bird", "birds", "recall_0.05",
//  "recall_0.1", "mean_views_seeing", "perched"}]} (docs/reconstruct.md).
std::string CandidateEvalJson(const CandidateEvalReport& report, const CandidateEvalOptions& options);

}  // namespace aviary
