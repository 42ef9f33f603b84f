// `aviary eval detections`: a detections.rle file scored against a simulated dataset's truth
// (truth/instances/<camera>.inst, read with io/instance_io, and the birds' states in
// truth/trajectories.csv).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "aviary/detect/detection_metrics.h"

namespace aviary {

struct DetectionEvalReport {
  DetectionEvaluation evaluation;
  std::vector<std::string> cameras;  // per_view's order (the detections file's)
  long frames = 0;                   // frames of the detections file scored
  std::string sources;               // the mask sources scored (DetectionEvalOptions)
  bool join_shadows = false;         // shadow masks merged first (DetectionEvalOptions)
  int min_pixels = 20;               // the truths' least visible pixels (DetectionEvalOptions)
};

// Scores every frame of `detections` against `dataset`'s truth: perched = perched, hopping
// or floor; flying = flying. InputError naming the file when the dataset has no
// truth/instances (made with --no-render) or no trajectories, a camera of the detections has
// no instance file or another image size, a frame is beyond the truth, or a bird of an
// instance map has no state at that frame.
DetectionEvalReport EvaluateDetectionsOnDataset(const std::filesystem::path& dataset,
                                                const std::filesystem::path& detections,
                                                const DetectionEvalOptions& options);

// The printed table: overall, perched, flying, then one row per view; the misses' reasons by
// state; recall and reasons by the birds' visible size (kSizeBinEdges), by state; then the
// `bird_views` bird-views with the most misses (none for 0).
std::string DetectionEvalTable(const DetectionEvalReport& report, int bird_views = 0);
// {"overall": {"precision", "recall", ...}, "perched": {...}, "flying": {...},
//  "per_view": [{"camera", "precision", "recall", ...}], "by_size": [{"min_pixels",
//  "max_pixels" (null for the last bin), "perched": {...}, "flying": {...}}],
//  "per_bird_view": [{"camera", "bird", "truths", "perched", "found", "recall",
//  "mean_visible_pixels", "misses": {...}}], ...}
//  (docs/detect.md).
std::string DetectionEvalJson(const DetectionEvalReport& report,
                              const DetectionEvalOptions& options);

}  // namespace aviary
