// The WILD evaluator: a tracker's predicted end points of the motion sequences against the
// annotated ones, as the paper reports them (Table "tracking-result"): AC_d, the fraction of
// sequences whose predicted head lies within d metres of the true end head, for d = 0.1,
// 0.3, 0.5 and 1.0 m, per length bin (<= 100, 101-300, > 300 frames) and overall.
// Rules (docs/wild.md): within means distance <= d; a motion sequence without a prediction
// is a failure at every d and is counted as missing; a prediction for an unknown, a
// stationary or an already predicted sequence is an InputError naming its line.
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "aviary/wild/dataset.h"

namespace aviary {

inline constexpr std::array<double, 4> kWildThresholds = {0.1, 0.3, 0.5, 1.0};  // metres

struct WildPrediction {
  long seq_id = 0;
  Eigen::Vector3d head = Eigen::Vector3d::Zero();  // predicted head at end_frame, metres
  std::string where;  // "file:line: " of the row it was read from; empty when made in code
};

// Reads `seq_id,x,y,z` (header line required; other columns allowed and ignored; finite
// numbers). Rows are checked against a dataset by EvaluateWild, not here.
std::vector<WildPrediction> ReadWildPredictions(const std::filesystem::path& path);

// One row of the table: sequences of one length bin (or all of them).
struct WildAccuracy {
  std::string name;              // "<=100", "101-300", ">300" or "all"
  long count = 0;                // motion sequences in the bin
  long missing = 0;              // of which without a prediction
  std::array<long, 4> within{};  // sequences within kWildThresholds[i] (distance <= d)
  // within / count; NaN for an empty bin.
  double Accuracy(std::size_t threshold) const;
};

struct WildSequenceResult {
  long seq_id = 0;
  long length = 0;  // frames
  bool predicted = false;
  double distance = 0;  // metres; +infinity without a prediction
};

struct WildEvalResult {
  std::vector<WildAccuracy> bins;  // the three length bins, in order
  WildAccuracy overall;
  long missing = 0;                           // motion sequences without a prediction
  std::vector<long> missing_ids;              // their seq_ids, in dataset order
  std::vector<WildSequenceResult> sequences;  // every motion sequence, in dataset order
};

// Length bin of a sequence of `length` frames: 0 (<= 100), 1 (101-300) or 2 (> 300).
int WildLengthBin(long length);

// Scores `predictions` against `dataset`'s motion sequences (see the rules above).
WildEvalResult EvaluateWild(const WildDataset& dataset,
                            const std::vector<WildPrediction>& predictions);

// The paper's table layout: Length, Count, AC0.1, AC0.3, AC0.5, AC1.0 ("-" for empty bins).
std::string FormatWildTable(const WildEvalResult& result);

// {"bins": [{"name", "count", "AC0.1", "AC0.3", "AC0.5", "AC1.0"}, ...], "overall": {...},
//  "missing": n}; empty bins have null accuracies.
nlohmann::json WildEvalToJson(const WildEvalResult& result);

}  // namespace aviary
