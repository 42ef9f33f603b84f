// `aviary wild ...`: the WILD dataset toolkit (docs/wild.md). Each command parses its
// options and calls the library function of src/aviary/wild that tests call directly.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <nlohmann/json.hpp>

#include "aviary/cli/command.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"
#include "aviary/wild/dataset.h"
#include "aviary/wild/evaluate.h"
#include "aviary/wild/show.h"
#include "aviary/wild/stats.h"

namespace aviary::cli {
namespace {

namespace fs = std::filesystem;

// Writes `json` and the effective options beside it.
void WriteJson(const OptionRegistry& r, const fs::path& path, const nlohmann::json& json) {
  WriteFileAtomically(path, json.dump(2) + "\n");
  r.WriteEffective(EffectiveOptionsPathFor(path, false));
}

class WildInfo : public Command {
 public:
  void Register(OptionRegistry& r) override {
    r.Required(r.Add("dataset", &dir_, "WILD dataset directory", "dataset"));
  }
  void Run(const OptionRegistry&) override {
    fmt::print("{}", DescribeWildDataset(WildDataset::Open(dir_)));
  }

 private:
  fs::path dir_;
};

class WildEval : public Command {
 public:
  void Register(OptionRegistry& r) override {
    r.Required(r.Add("dataset", &dir_, "WILD dataset directory"));
    r.Required(r.Add("pred", &pred_,
                     "predictions CSV: header 'seq_id,x,y,z', one row per motion sequence, "
                     "the predicted head at its end frame in metres"));
    r.Add("json", &json_, "also write the results as JSON here (effective options beside it)");
  }
  void Run(const OptionRegistry& r) override {
    const WildDataset dataset = WildDataset::Open(dir_);
    const WildEvalResult result = EvaluateWild(dataset, ReadWildPredictions(pred_));
    if (result.missing > 0) {
      std::vector<long> shown(
          result.missing_ids.begin(),
          result.missing_ids.begin() + std::min<std::size_t>(10, result.missing_ids.size()));
      spdlog::warn(
          "{} of {} motion sequences have no prediction and count as failures: seq_id "
          "{}{}",
          result.missing, dataset.motion_count(), fmt::join(shown, ", "),
          result.missing > 10 ? ", ..." : "");
    }
    if (!json_.empty()) WriteJson(r, json_, WildEvalToJson(result));
    fmt::print("WILD: {} motion sequences, {} predicted, {} missing (distance <= d counts)\n{}",
               dataset.motion_count(), dataset.motion_count() - result.missing, result.missing,
               FormatWildTable(result));
  }

 private:
  fs::path dir_, pred_, json_;
};

class WildShow : public Command {
 public:
  void Register(OptionRegistry& r) override {
    r.Required(r.Add("dataset", &dir_, "WILD dataset directory", "dataset"));
    r.Required(r.Add("seq", &options_.sequence_index,
                     "motion sequence index (0-based, in sequences.csv order)"));
    r.Required(r.Add("out", &options_.out, "video to write (.mp4)"));
    r.Add("preroll", &options_.preroll, "frames before the sequence's start to include");
    r.Add("scale", &options_.scale, "size of each view in the grid relative to the video");
  }
  void Run(const OptionRegistry& r) override {
    options_.Check();
    const WildDataset dataset = WildDataset::Open(dir_);
    const WildShowResult result = ShowWildSequence(dataset, options_);
    r.WriteEffective(EffectiveOptionsPathFor(options_.out, false));
    const WildSequence& s = dataset.motion(static_cast<std::size_t>(options_.sequence_index));
    fmt::print(
        "wrote {} ({} frames, {} of pre-roll, {}x{}, {}): seq {} start seen by {}, end "
        "by {}\n",
        options_.out.string(), result.frames, result.preroll, result.width, result.height,
        result.codec, s.seq_id,
        result.views_seeing_start.empty()
            ? "no camera"
            : fmt::format("{}", fmt::join(result.views_seeing_start, " ")),
        result.views_seeing_end.empty()
            ? "no camera"
            : fmt::format("{}", fmt::join(result.views_seeing_end, " ")));
  }

 private:
  fs::path dir_;
  WildShowOptions options_;
};

class WildStatsCommand : public Command {
 public:
  void Register(OptionRegistry& r) override {
    r.Required(r.Add("dataset", &dir_, "WILD dataset directory", "dataset"));
    r.Add("json", &json_, "also write the statistics as JSON here (effective options beside it)");
  }
  void Run(const OptionRegistry& r) override {
    const WildStats stats = ComputeWildStats(WildDataset::Open(dir_));
    if (!json_.empty()) WriteJson(r, json_, WildStatsToJson(stats));
    fmt::print("{}", FormatWildStats(stats));
  }

 private:
  fs::path dir_, json_;
};

}  // namespace

std::vector<CommandSpec> WildCommands() {
  return {
      Spec<WildInfo>("wild info", "summarize a WILD dataset: sequences, birds, songs, recording"),
      Spec<WildEval>("wild eval", "score predicted end points: AC@0.1/0.3/0.5/1.0 m by length"),
      Spec<WildShow>("wild show", "video of a motion sequence with its endpoints in every view"),
      Spec<WildStatsCommand>("wild stats",
                             "perching and flight statistics of a dataset beside the paper's"),
  };
}

}  // namespace aviary::cli
