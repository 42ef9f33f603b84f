#include "aviary/wild/evaluate.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "aviary/util/csv.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

const char* const kBinNames[] = {"<=100", "101-300", ">300"};

std::string ThresholdKey(std::size_t i) { return fmt::format("AC{:.1f}", kWildThresholds[i]); }

void Add(WildAccuracy& row, const WildSequenceResult& s) {
  ++row.count;
  if (!s.predicted) ++row.missing;
  for (std::size_t i = 0; i < kWildThresholds.size(); ++i) {
    if (s.distance <= kWildThresholds[i]) ++row.within[i];
  }
}

std::string Where(const WildPrediction& p) {
  return p.where.empty() ? fmt::format("prediction for seq_id {}: ", p.seq_id) : p.where;
}

nlohmann::json RowToJson(const WildAccuracy& row) {
  nlohmann::json j;
  j["name"] = row.name;
  j["count"] = row.count;
  for (std::size_t i = 0; i < kWildThresholds.size(); ++i) {
    const double ac = row.Accuracy(i);
    j[ThresholdKey(i)] = std::isnan(ac) ? nlohmann::json(nullptr) : nlohmann::json(ac);
  }
  return j;
}

}  // namespace

double WildAccuracy::Accuracy(std::size_t threshold) const {
  if (count == 0) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<double>(within.at(threshold)) / static_cast<double>(count);
}

int WildLengthBin(long length) { return length <= 100 ? 0 : length <= 300 ? 1 : 2; }

std::vector<WildPrediction> ReadWildPredictions(const std::filesystem::path& path) {
  CsvReader csv(path, {"seq_id", "x", "y", "z"});
  const int id = csv.Column("seq_id"), x = csv.Column("x"), y = csv.Column("y"),
            z = csv.Column("z");
  std::vector<WildPrediction> predictions;
  while (csv.Next()) {
    WildPrediction p;
    p.seq_id = csv.Int(id);
    p.head = {csv.Double(x), csv.Double(y), csv.Double(z)};
    p.where = csv.Where();
    predictions.push_back(std::move(p));
  }
  return predictions;
}

WildEvalResult EvaluateWild(const WildDataset& dataset,
                            const std::vector<WildPrediction>& predictions) {
  std::map<long, const WildPrediction*> by_id;
  for (const auto& p : predictions) {
    const WildSequence* s = dataset.FindSequence(p.seq_id);
    if (!s) ThrowInput("{}seq_id {} is not a sequence of the dataset", Where(p), p.seq_id);
    if (s->kind != SequenceKind::kMotion) {
      ThrowInput("{}seq_id {} is a stationary sequence; WILD predicts motion sequences only",
                 Where(p), p.seq_id);
    }
    if (!p.head.allFinite()) ThrowInput("{}the predicted point is not finite", Where(p));
    const auto [it, inserted] = by_id.emplace(p.seq_id, &p);
    if (!inserted) {
      ThrowInput("{}seq_id {} is predicted twice (first at {})", Where(p), p.seq_id,
                 Where(*it->second));
    }
  }
  WildEvalResult result;
  for (const char* name : kBinNames) result.bins.push_back(WildAccuracy{name});
  result.overall.name = "all";
  for (std::size_t i = 0; i < dataset.motion_count(); ++i) {
    const WildSequence& s = dataset.motion(i);
    WildSequenceResult r{s.seq_id, s.length(), false, std::numeric_limits<double>::infinity()};
    if (const auto it = by_id.find(s.seq_id); it != by_id.end()) {
      r.predicted = true;
      r.distance = (it->second->head - s.end_head).norm();
    } else {
      ++result.missing;
      result.missing_ids.push_back(s.seq_id);
    }
    Add(result.bins[WildLengthBin(r.length)], r);
    Add(result.overall, r);
    result.sequences.push_back(r);
  }
  return result;
}

std::string FormatWildTable(const WildEvalResult& result) {
  std::string text = fmt::format("{:<10} {:>6}", "Length", "Count");
  for (std::size_t i = 0; i < kWildThresholds.size(); ++i)
    text += fmt::format(" {:>6}", ThresholdKey(i));
  text += "\n";
  auto row = [&](const WildAccuracy& r) {
    text += fmt::format("{:<10} {:>6}", r.name, r.count);
    for (std::size_t i = 0; i < kWildThresholds.size(); ++i) {
      const double ac = r.Accuracy(i);
      text += std::isnan(ac) ? fmt::format(" {:>6}", "-") : fmt::format(" {:>6.2f}", ac);
    }
    text += "\n";
  };
  for (const auto& bin : result.bins) row(bin);
  row(result.overall);
  return text;
}

nlohmann::json WildEvalToJson(const WildEvalResult& result) {
  nlohmann::json j;
  j["bins"] = nlohmann::json::array();
  for (const auto& bin : result.bins) j["bins"].push_back(RowToJson(bin));
  j["overall"] = RowToJson(result.overall);
  j["missing"] = result.missing;
  return j;
}

}  // namespace aviary
