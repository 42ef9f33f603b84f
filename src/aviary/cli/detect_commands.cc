// `aviary detect` (instance masks from a recording) and `aviary eval detections` (their
// precision and recall against a simulated dataset's truth).
#include <filesystem>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "aviary/cli/command.h"
#include "aviary/detect/detect_recording.h"
#include "aviary/detect/learned/learned_detect.h"
#include "aviary/detect/learned/learned_segmenter.h"
#include "aviary/io/recording.h"
#include "aviary/detect/detection_eval.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"

namespace aviary::cli {
namespace {

namespace fs = std::filesystem;

bool SameFile(const fs::path& a, const fs::path& b) {
  std::error_code error;
  return fs::weakly_canonical(a, error) == fs::weakly_canonical(b, error);
}

class Detect : public Command {
 public:
  void Register(OptionRegistry& r) override {
    MotionDetectorOptions& m = options_.motion;
    r.Required(r.Add("recording", &recording_, "recording directory (docs/formats.md)"));
    r.Required(r.Add("out", &out_, "detections file to write (detections.rle, docs/formats.md)"));
    r.Add("model", &model_,
          "CNN instance-segmentation model: a learned segmenter (.pt, aviary detect train); "
          "other backends are not built yet");
    r.Add("cnn_only", &cnn_only_, "with --model: the CNN's masks only, no background subtraction",
          "--cnn-only");
    r.Add("start", &options_.start, "first frame to detect");
    r.Add("frames", &options_.frames, "frames to detect from --start (-1: to the end)");
    r.Add("preroll", &m.preroll,
          "frames before --start that the background models learn first (fewer when --start "
          "is smaller; none from frame 0)");
    r.Add("motion.history", &m.history, "MOG2 history, frames", "--history");
    r.Add("motion.var_threshold", &m.var_threshold,
          "MOG2 squared Mahalanobis distance to the background model", "--var-threshold");
    // A flag that turns the default off: boolean options are flags that can only be set.
    r.Add("motion.no_shadow_detection", &no_shadow_detection_,
          "turn MOG2's shadow detection off (shadows then count as foreground)",
          "--no-shadow-detection");
    r.Add("motion.learning_rate", &m.learning_rate,
          "MOG2 learning rate per frame (negative: automatic, 1 / min(frames, history))",
          "--learning-rate");
    r.Add("motion.open_size", &m.open_size, "opening kernel side, pixels (0 or 1: none)",
          "--open-size");
    r.Add("motion.close_size", &m.close_size, "closing kernel side, pixels (0 or 1: none)",
          "--close-size");
    r.Add("motion.min_area", &m.min_area, "smallest foreground component kept, pixels",
          "--min-area");
    r.Add("motion.max_pixels", &m.max_pixels,
          "pixel cap per mask: larger masks are subsampled on a regular grid", "--max-pixels");
  }

  void Run(const OptionRegistry& r) override {
    // Stop-gap route for the learned segmenter until the general --model fusion lands.
    const bool learned = model_.extension() == ".pt";
    if (!model_.empty() && !learned) {
      ThrowInput("--model {}: only learned segmenter models (.pt) are built yet; run without "
                 "--model for background subtraction only",
                 model_.string());
    }
    if (cnn_only_ && !learned) ThrowInput("--cnn-only needs --model");
    options_.motion.detect_shadows = !no_shadow_detection_;
    options_.motion.Check();
    const Recording recording = Recording::Open(recording_);
    if (fs::is_directory(out_)) ThrowInput("--out {} is a directory", out_.string());
    if (!learned) spdlog::info("no --model given: CNN detection off, background subtraction only");
    long next_report = 0;
    const auto progress = [&](long done, long total) {
      if (done * 10 >= next_report * total || done == total) {
        spdlog::info("detect: {} of {} frames ({}%)", done, total, done * 100 / total);
        next_report = done * 10 / total + 1;
      }
    };
    DetectRecordingResult result;
    if (learned) {
      const auto segmenter = LoadLearnedSegmenter(model_);
      spdlog::info("CNN: {}{}", segmenter->Describe(),
                   cnn_only_ ? " alone" : ", fused with background subtraction");
      LearnedDetectOptions options;
      options.recording = options_;
      options.fuse = !cnn_only_;
      result = DetectRecordingLearned(recording, out_, options, *segmenter, progress);
    } else {
      result = DetectRecording(recording, out_, options_, progress);
    }
    r.WriteEffective(EffectiveOptionsPathFor(out_, false));
    fmt::print("wrote {}: {} frames x {} views, {} masks ({} subsampled by the pixel cap), after "
               "{} frames of pre-roll\n",
               out_.string(), result.frames, recording.cameras().size(), result.masks,
               result.capped_masks, result.preroll);
  }

 private:
  fs::path recording_, out_, model_;
  bool no_shadow_detection_ = false, cnn_only_ = false;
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
    r.Add("json", &json_, "write every figure to this JSON file (and its .options.toml)");
  }

  void Run(const OptionRegistry& r) override {
    options_.Check();
    if (!json_.empty() && SameFile(json_, detections_)) {
      ThrowInput("--json {} would overwrite the detections", json_.string());
    }
    const DetectionEvalReport report = EvaluateDetectionsOnDataset(dataset_, detections_, options_);
    if (!json_.empty()) {
      WriteFileAtomically(json_, DetectionEvalJson(report, options_));
      r.WriteEffective(EffectiveOptionsPathFor(json_, false));
    }
    fmt::print("{}", DetectionEvalTable(report));
  }

 private:
  fs::path dataset_, detections_, json_;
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
