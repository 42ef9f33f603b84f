// `aviary eval ...`: evaluators that compare a tracker's output with ground truth.
#include <filesystem>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "aviary/cli/command.h"
#include "aviary/reconstruct/candidate_eval.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"
#include "aviary/wild/mot_io.h"
#include "aviary/wild/mot_metrics.h"
#include "aviary/wild/mot_report.h"

namespace aviary::cli {
namespace {

namespace fs = std::filesystem;

// Whether the option with TOML key `key` was given on the command line. A --config file may
// hold both --iou and --dist (the effective options written beside every output do, and they
// must work as --config), so only flags can contradict the format.
bool OnCommandLine(const OptionRegistry& registry, std::string_view key) {
  for (const auto& entry : registry.entries()) {
    if (entry.key == key) return entry.cli_option != nullptr && entry.cli_option->count() > 0;
  }
  return false;
}

class EvalMot : public Command {
 public:
  void Register(OptionRegistry& r) override {
    r.Required(r.Add("gt", &gt_, "ground truth, MOTChallenge text (docs/formats.md)"));
    r.Required(r.Add("pred", &pred_, "tracker output to evaluate, MOTChallenge text"));
    r.Required(r.Add("format", &format_,
                     "mot2d (boxes, matched by IoU) or mot3d (world points, by distance)"));
    r.Add("iou", &options_.iou, "mot2d: least IoU for a gt and a predicted box to match");
    r.Add("dist", &options_.dist,
          "mot3d: largest distance (m) for a gt and a predicted point to match; HOTA's "
          "similarity is 1 - d / dist");
    r.Add("json", &json_, "write every figure to this JSON file (and its .options.toml)");
  }

  void Run(const OptionRegistry& r) override {
    const MotFormat format = ParseFormat();
    if (OnCommandLine(r, "iou") && OnCommandLine(r, "dist")) {
      ThrowInput("give --iou (mot2d) or --dist (mot3d), not both");
    }
    if (format == MotFormat::kMot3d && OnCommandLine(r, "iou")) {
      ThrowInput("--iou is for mot2d boxes; mot3d points are matched by --dist METRES");
    }
    if (format == MotFormat::kMot2d && OnCommandLine(r, "dist")) {
      ThrowInput("--dist is for mot3d points; mot2d boxes are matched by --iou");
    }
    options_.Check();
    if (!json_.empty() && (SameFile(json_, gt_) || SameFile(json_, pred_))) {
      ThrowInput("--json {} would overwrite an input", json_.string());
    }
    const MotSequence gt = ReadMotFile(gt_, format, MotRole::kGroundTruth);
    const MotSequence pred = ReadMotFile(pred_, format, MotRole::kPrediction);
    const MotMetrics metrics = EvaluateMot(gt, pred, options_);
    const MotReportInputs inputs{gt_.string(), pred_.string(), options_, gt.ignored_rows};
    if (!json_.empty()) {
      WriteFileAtomically(json_, MotMetricsJson(metrics, inputs));
      r.WriteEffective(EffectiveOptionsPathFor(json_, false));
    }
    fmt::print("{}", MotMetricsTable(metrics, inputs));
  }

 private:
  MotFormat ParseFormat() const {
    try {
      return ParseMotFormat(format_);
    } catch (const InputError& e) {
      ThrowInput("--format: {}", e.what());
    }
  }

  fs::path gt_, pred_, json_;
  std::string format_;
  MotMatchOptions options_;
};

class EvalCandidates : public Command {
 public:
  void Register(OptionRegistry& r) override {
    r.Required(r.Add("dataset", &dataset_,
                     "simulated dataset directory (truth/instances, truth/trajectories.csv)"));
    r.Required(r.Add("candidates", &candidates_, "candidates file (aviary reconstruct --out)"));
    r.Add("min_pixels", &options_.min_pixels,
          "visible pixels a bird needs in a view for that view to see it");
    r.Add("min_views", &options_.min_views, "views that must see a bird for it to be scored");
    r.Add("match_radius", &options_.match_radius,
          "ghost: no bird this near; merge: nearest candidate of two birds both this near (m)");
    r.Add("per_bird", &per_bird_,
          "also print each bird's recall and the views that see it (the JSON has them always)");
    r.Add("json", &json_, "write every figure to this JSON file (and its .options.toml)");
  }

  void Run(const OptionRegistry& r) override {
    options_.Check();
    if (!json_.empty() && SameFile(json_, candidates_)) {
      ThrowInput("--json {} would overwrite the candidates", json_.string());
    }
    const CandidateEvalReport report = EvaluateCandidates(dataset_, candidates_, options_);
    if (!json_.empty()) {
      WriteFileAtomically(json_, CandidateEvalJson(report, options_));
      r.WriteEffective(EffectiveOptionsPathFor(json_, false));
    }
    fmt::print("{}", CandidateEvalTable(report, per_bird_));
  }

 private:
  fs::path dataset_, candidates_, json_;
  bool per_bird_ = false;
  CandidateEvalOptions options_;
};

}  // namespace

std::vector<CommandSpec> EvalCommands() {
  return {
      Spec<EvalMot>("eval mot",
                    "CLEAR MOT, IDF1 and HOTA of a tracker's output against ground truth"),
      Spec<EvalCandidates>("eval candidates",
                           "recall, ghosts and merges of 3D candidates against a simulated dataset"),
  };
}

}  // namespace aviary::cli
