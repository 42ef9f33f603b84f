// The options of the pipeline's stages, declared once and shared by every command that runs
// them (`detect`, `reconstruct`, `track`, `run`, `wild benchmark`), so that a flag means the
// same everywhere and a --config file written by one command is read by another.
#pragma once

#include <filesystem>
#include <string>

#include "aviary/detect/detect_recording.h"
#include "aviary/detect/motion_detector.h"
#include "aviary/detect/segmenter.h"
#include "aviary/pipeline/run.h"
#include "aviary/reconstruct/reconstructor.h"
#include "aviary/track/departures.h"
#include "aviary/track/track.h"
#include "aviary/util/options.h"

namespace aviary::cli {

// The background-subtraction options that are not plain fields of MotionDetectorOptions on
// the command line: a flag that turns a default off, a named choice.
struct MotionFlags {
  bool no_shadow_detection = false;
  bool no_shadow_masks = false;
  std::string input = "colour";  // --background-input: colour | grey
  // Sets `m`'s detect_shadows and colour; InputError for an unknown --background-input.
  void Apply(MotionDetectorOptions* m) const;
};
// Background subtraction: --history, --var-threshold, ... (keys motion.*).
void RegisterMotionOptions(OptionRegistry& r, MotionDetectorOptions* m, MotionFlags* flags);
// The CNN: --model, --score-threshold, --mask-threshold (keys model, cnn.*).
void RegisterSegmenterOptions(OptionRegistry& r, std::filesystem::path* model,
                              SegmenterOptions* options);
// How the two detectors are combined: --no-motion, --cnn-every, --cnn-rerun-change,
// --cnn-drop-change, --cnn-change-frames, --fusion-overlap, --fusion-prefer (the caller parses
// `fusion_prefer` and sets use_motion).
void RegisterFusionOptions(OptionRegistry& r, DetectorOptions* d, bool* no_motion,
                           std::string* fusion_prefer);
// Reconstruction thresholds (both methods) and tracking thresholds (LPT, re-tracking), with
// config keys `prefix + name` (`aviary reconstruct` and `aviary track`: no prefix; commands
// running several stages: "reconstruct." and "track."); the flags are the same for all.
void RegisterReconstructOptions(OptionRegistry& r, ReconstructOptions* o,
                                const std::string& prefix = "");
void RegisterTrackerOptions(OptionRegistry& r, TrackerOptions* o, const std::string& prefix = "");
void RegisterRestOptions(OptionRegistry& r, RestOptions* o, const std::string& prefix = "");

// The segmenter for a model file, by extension: `.pt` the learned segmenter (libtorch),
// `.onnx` / `.pb` OpenCV DNN. Loads one at once to check the file (InputError naming it),
// sets `description` to its Describe() and `score_threshold` to the score threshold its
// segmenters apply (--score-threshold, or when it is 0 the model's own: a .pt header's
// min_score, kDnnScoreThreshold for .onnx / .pb) when given, and returns a factory making one
// per view.
SegmenterFactory MakeSegmenterFactory(const std::filesystem::path& model,
                                      const SegmenterOptions& options,
                                      std::string* description = nullptr,
                                      double* score_threshold = nullptr);


// Every stage's options for a command that runs the whole pipeline.
class StageOptions {
 public:
  void Register(OptionRegistry& r, RunOptions* run);
  // After the registry is finalized: checks and fills `run` (method, segmenter factory...).
  void Apply(RunOptions* run);
  // The same for a run from precomputed detections: detector options are ignored (a warning
  // when --model is given).
  void ApplyWithoutDetectors(RunOptions* run);

 private:
  std::filesystem::path model_;
  SegmenterOptions segmenter_;
  std::string method_ = "pointcloud";
  MotionFlags motion_flags_;
  bool no_motion_ = false;
  std::string fusion_prefer_ = "motion";
};

}  // namespace aviary::cli
