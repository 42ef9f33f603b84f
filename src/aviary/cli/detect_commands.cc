// `aviary detect` (instance masks from a recording) and `aviary eval detections` (their
// precision and recall against a simulated dataset's truth).
#include <algorithm>
#include <filesystem>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "aviary/cli/command.h"
#include "aviary/cli/stage_options.h"
#include "aviary/detect/detect_recording.h"
#include "aviary/detect/recorded_segmenter.h"
#include "aviary/detect/segmenter.h"
#include "aviary/io/recording.h"
#include "aviary/detect/detection_eval.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"

namespace aviary::cli {
namespace {

namespace fs = std::filesystem;

class Detect : public Command {
 public:
  void Register(OptionRegistry& r) override {
    MotionDetectorOptions& m = options_.motion;
    r.Required(r.Add("recording", &recording_, "recording directory (docs/formats.md)"));
    r.Required(r.Add("out", &out_, "detections file to write (detections.rle, docs/formats.md)"));
    RegisterSegmenterOptions(r, &model_, &segmenter_);
    RegisterFusionOptions(r, &options_, &no_motion_, &fusion_prefer_);
    r.Add("start", &options_.start, "first frame to detect");
    r.Add("frames", &options_.frames, "frames to detect from --start (-1: to the end)");
    r.Add("cnn_out", &options_.cnn_out,
          "also write the CNN masks that went into the fusion on every frame to this file (a "
          "detections file, for --cnn-in)",
          "--cnn-out");
    r.Add("cnn_in", &cnn_in_,
          "replay the CNN masks of a --cnn-out file instead of running a model (re-tune "
          "background subtraction, fusion and the CNN filters without the network); the "
          "file's masks already follow its own run's --cnn-every and opening (they are opened "
          "again only by an explicit --cnn-opening)",
          "--cnn-in");
    RegisterMotionOptions(r, &m, &motion_flags_);
  }

  void Run(const OptionRegistry& r) override {
    motion_flags_.Apply(&options_.motion);
    options_.use_motion = !no_motion_;
    options_.fusion_prefer = ParseFusionPrefer(fusion_prefer_);
    options_.motion.Check();
    segmenter_.Check();
    if (no_motion_ && model_.empty() && cnn_in_.empty()) {
      ThrowInput("--no-motion needs --model or --cnn-in: without either detector nothing would "
                 "be found");
    }
    const Recording recording = Recording::Open(recording_);
    if (fs::is_directory(out_)) ThrowInput("--out {} is a directory", out_.string());
    if (!options_.cnn_out.empty()) {
      if (model_.empty() && cnn_in_.empty()) {
        ThrowInput("--cnn-out needs --model (or --cnn-in): without a CNN there is nothing to "
                   "write");
      }
      if (fs::weakly_canonical(options_.cnn_out) == fs::weakly_canonical(out_)) {
        ThrowInput("--cnn-out {} is the --out file", options_.cnn_out.string());
      }
      if (fs::is_directory(options_.cnn_out)) {
        ThrowInput("--cnn-out {} is a directory", options_.cnn_out.string());
      }
    }
    if (!cnn_in_.empty()) {
      if (!model_.empty()) ThrowInput("--cnn-in and --model: give one CNN, not both");
      // Replayed at every --cnn-every-th frame and reused between, the masks of a file
      // recorded on every frame (or on the same schedule from the same --start) are that
      // run's, so the stale-mask drop can be tuned on them; a re-run would replay the same
      // stale masks.
      if (options_.cnn_rerun_change > 0) {
        ThrowInput("--cnn-in replays recorded masks: --cnn-rerun-change has no CNN to run "
                   "again (--cnn-every and --cnn-drop-change apply to the replayed masks)");
      }
      // The recorded masks were opened by their own run already. Opening them again by the
      // default share moves a few outline pixels (the disc depends on each piece's size, so
      // the opening is not idempotent on the pixel grid: s8's first minute replayed gave
      // 475,271 masks where its direct run had written 474,713), and the replay would no
      // longer write its recording run's detections. Only an explicit --cnn-opening (on the
      // command line or in --config) opens them again; the effective options say 0 otherwise.
      const bool opening_given = std::ranges::any_of(r.entries(), [](const auto& entry) {
        return entry.key == "cnn.opening" && entry.set;
      });
      if (!opening_given) segmenter_.opening = 0;
      const SegmenterFactory recorded = RecordedSegmenters(
          cnn_in_, DetectionCamerasOf(recording), segmenter_.score_threshold);
      const double elongation = segmenter_.max_elongation, opening = segmenter_.opening;
      options_.segmenter = [recorded, elongation, opening] {
        return WithShapeFilter(recorded(), elongation, opening);
      };
      spdlog::info("CNN masks replayed from {} (score >= {}{}{}), {}", cnn_in_.string(),
                   segmenter_.score_threshold,
                   opening > 0 ? fmt::format(", opened by {}", opening) : "",
                   elongation > 0 ? fmt::format(", elongation < {}", elongation) : "",
                   no_motion_ ? "alone (--no-motion)" : "fused with background subtraction");
    } else if (model_.empty()) {
      spdlog::info("no --model given: CNN detection off, background subtraction only");
    } else {
      std::string backend;
      double score = 0;
      options_.segmenter = MakeSegmenterFactory(model_, segmenter_, &backend, &score);
      spdlog::info("CNN detection: {} (score >= {}, mask > {}), {}", backend, score,
                   segmenter_.mask_threshold,
                   no_motion_ ? "alone (--no-motion)"
                              : fmt::format("fused with background subtraction (overlap >= {}, "
                                            "{} masks kept)",
                                            options_.fusion_overlap, fusion_prefer_));
    }
    long next_report = 0;
    const auto progress = [&](long done, long total) {
      if (done * 10 >= next_report * total || done == total) {
        spdlog::info("detect: {} of {} frames ({}%)", done, total, done * 100 / total);
        next_report = done * 10 / total + 1;
      }
    };
    const DetectRecordingResult result = DetectRecording(recording, out_, options_, progress);
    r.WriteEffective(EffectiveOptionsPathFor(out_, false));
    fmt::print("wrote {}: {} frames x {} views, {} masks ({} subsampled by the pixel cap), after "
               "{} frames of pre-roll\n",
               out_.string(), result.frames, recording.cameras().size(), result.masks,
               result.capped_masks, result.preroll);
    if (options_.segmenter) {
      fmt::print("CNN: {} {} view-frames, {} masks; {} {} masks dropped as duplicates of a "
                 "{} mask\n",
                 cnn_in_.empty() ? "ran on" : "replayed on", result.cnn_runs, result.cnn_masks,
                 result.duplicates,
                 fusion_prefer_ == "motion" ? "CNN" : "motion", fusion_prefer_);
      if (options_.cnn_rerun_change > 0) {
        fmt::print("CNN: {} of its runs on change (--cnn-rerun-change {}, "
                   "--cnn-change-frames {})\n",
                   result.cnn_reruns, options_.cnn_rerun_change, options_.cnn_change_frames);
      }
      if (options_.cnn_drop_change > 0) {
        fmt::print("CNN: {} reused masks dropped as stale (--cnn-drop-change {}, "
                   "--cnn-drop-max-motion {}, --cnn-change-frames {})\n",
                   result.cnn_stale, options_.cnn_drop_change, options_.cnn_drop_max_motion,
                   options_.cnn_change_frames);
      }
    }
    if (options_.hold.still_frames > 0) {
      fmt::print("held: {} masks of landed birds held, {} let go (--hold-still-frames {})\n",
                 result.held_taken, result.held_dropped, options_.hold.still_frames);
    }
  }

 private:
  fs::path recording_, out_, model_, cnn_in_;
  MotionFlags motion_flags_;
  bool no_motion_ = false;
  std::string fusion_prefer_ = "motion";
  SegmenterOptions segmenter_;
  DetectRecordingOptions options_;
};

class EvalDetections : public Command {
 public:
  void Register(OptionRegistry& r) override {
    r.Required(r.Add("dataset", &dataset_,
                     "simulated dataset directory (truth/instances, truth/trajectories.csv)"));
    r.Required(r.Add("detections", &detections_, "detections file (aviary detect --out)"));
    r.Add("iou", &options_.iou, "least mask IoU for a mask and a truth instance to match");
    r.Add("min_pixels", &options_.min_pixels,
          "visible pixels a bird needs in a view to count as truth there");
    r.Add("sources", &options_.sources,
          "mask sources scored, comma-separated: motion, cnn, shadow, held (the others are "
          "ignored)");
    r.Add("join_shadows", &options_.join_shadows,
          "merge each view's shadow masks into the motion masks they touch first, as the 3D "
          "stage does (then --sources applies)");
    r.Add("bird_views", &bird_views_,
          "also print the N bird-views (one bird in one view over the frames) with the most "
          "misses: where the recall is lost (0: none; the JSON has them all)");
    r.Add("json", &json_, "write every figure to this JSON file (and its .options.toml)");
  }

  void Run(const OptionRegistry& r) override {
    options_.Check();
    if (bird_views_ < 0) ThrowInput("--bird-views {}: 0 (none) or more", bird_views_);
    if (!json_.empty() && SameFile(json_, detections_)) {
      ThrowInput("--json {} would overwrite the detections", json_.string());
    }
    const DetectionEvalReport report = EvaluateDetectionsOnDataset(dataset_, detections_, options_);
    if (!json_.empty()) {
      WriteFileAtomically(json_, DetectionEvalJson(report, options_));
      r.WriteEffective(EffectiveOptionsPathFor(json_, false));
    }
    fmt::print("{}", DetectionEvalTable(report, bird_views_));
  }

 private:
  fs::path dataset_, detections_, json_;
  int bird_views_ = 0;
  DetectionEvalOptions options_;
};

}  // namespace

std::vector<CommandSpec> DetectCommands() {
  return {
      Spec<Detect>("detect", "instance masks of the birds in every frame and view of a recording"),
      Spec<EvalDetections>("eval detections",
                           "precision and recall of detections against a simulated dataset"),
  };
}

}  // namespace aviary::cli
