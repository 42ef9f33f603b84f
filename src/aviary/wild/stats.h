// What a WILD dataset holds: counts for `aviary wild info`, and the behaviour statistics the
// paper reports for its dataset (`aviary wild stats`), which tell whether a simulated flock
// behaves like the real one.
#pragma once

#include <array>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "aviary/wild/dataset.h"

namespace aviary {

// The q-th quantile (q in [0, 1]) by linear interpolation between closest ranks: the value
// at position q (n - 1) of the sorted values (numpy.percentile's default, "linear"). NaN
// for no values.
double LinearQuantile(std::vector<double> values, double q);

inline constexpr std::array<double, 3> kWildStatQuantiles = {0.1, 0.5, 0.9};

struct WildStats {
  long stationary_count = 0;
  long motion_count = 0;
  // 10th, 50th, 90th percentiles of stationary sequence durations, seconds (length / fps),
  // and of motion sequence lengths, frames; NaN when there are none.
  std::array<double, 3> stationary_seconds{};
  std::array<double, 3> motion_frames{};
  // Mean distance between a motion sequence's start and end head, metres; NaN without any.
  double mean_motion_distance_m = 0;
};

// The paper's values (its dataset section): 3.7 / 17.6 / 165 s, 35 / 63 / 180 frames, 1.9 m.
WildStats PaperWildStats();

// Percentiles are pooled over all birds' sequences (the paper says "averaged across birds";
// with its per-bird counts unknown, pooling is the reproducible reading).
WildStats ComputeWildStats(const WildDataset& dataset);

// A table of each statistic beside the paper's, with the ratio.
std::string FormatWildStats(const WildStats& stats);
nlohmann::json WildStatsToJson(const WildStats& stats);

// The text of `aviary wild info`: sequences by kind, per bird, motion lengths by bin, songs,
// the recording (or "no recording").
std::string DescribeWildDataset(const WildDataset& dataset);

}  // namespace aviary
