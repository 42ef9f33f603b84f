#include "aviary/cli/stage_options.h"

#include <spdlog/spdlog.h>

#include "aviary/detect/learned/learned_segmenter.h"

#include "aviary/util/error.h"

namespace aviary::cli {

void RegisterMotionOptions(OptionRegistry& r, MotionDetectorOptions* m, bool* no_shadow_detection) {
  r.Add("preroll", &m->preroll,
        "frames before --start that the background models learn first (fewer when --start "
        "is smaller; none from frame 0)");
  r.Add("motion.history", &m->history, "MOG2 history, frames", "--history");
  r.Add("motion.var_threshold", &m->var_threshold,
        "MOG2 squared Mahalanobis distance to the background model", "--var-threshold");
  // A flag that turns the default off: boolean options are flags that can only be set.
  r.Add("motion.no_shadow_detection", no_shadow_detection,
        "turn MOG2's shadow detection off (shadows then count as foreground)",
        "--no-shadow-detection");
  r.Add("motion.learning_rate", &m->learning_rate,
        "MOG2 learning rate per frame (negative: automatic, 1 / min(frames, history))",
        "--learning-rate");
  r.Add("motion.open_size", &m->open_size, "opening kernel side, pixels (0 or 1: none)",
        "--open-size");
  r.Add("motion.close_size", &m->close_size, "closing kernel side, pixels (0 or 1: none)",
        "--close-size");
  r.Add("motion.min_area", &m->min_area, "smallest foreground component kept, pixels",
        "--min-area");
  r.Add("motion.max_pixels", &m->max_pixels,
        "pixel cap per mask (after fusion): larger masks are subsampled on a regular grid",
        "--max-pixels");
}

void RegisterSegmenterOptions(OptionRegistry& r, std::filesystem::path* model,
                              SegmenterOptions* c) {
  r.Add("model", model,
        "CNN instance-segmentation model: .pt (aviary detect train), .onnx (Aviary ONNX "
        "layout) or .pb with its .pbtxt (TensorFlow Mask R-CNN); docs/detect.md. Without it: "
        "background subtraction only");
  r.Add("cnn.pbtxt", &c->pbtxt, "graph text of a .pb model (default: beside it, .pbtxt)",
        "--pbtxt");
  r.Add("cnn.score_threshold", &c->score_threshold, "CNN instances scored below are dropped",
        "--score-threshold");
  r.Add("cnn.mask_threshold", &c->mask_threshold,
        "a pixel is in a CNN instance when its probability is above this", "--mask-threshold");
  r.Add("cnn.threads", &c->threads,
        "OpenCV threads for inference (process-wide; 0: OpenCV's default)", "--cnn-threads");
  r.Add("cnn.width", &c->input_width, "width frames are resized to for the CNN (0: as they are)",
        "--cnn-width");
  r.Add("cnn.height", &c->input_height,
        "height frames are resized to for the CNN (0: as they are)", "--cnn-height");
  r.Add("cnn.class_id", &c->class_id, "Mask R-CNN: keep only this class id (-1: every class)",
        "--cnn-class");
}

SegmenterFactory MakeSegmenterFactory(const std::filesystem::path& model,
                                      const SegmenterOptions& options) {
  options.Check();
  const bool learned = model.extension() == ".pt";
  LearnedSegmenterOptions learned_options;
  learned_options.threads = options.threads;
  learned_options.min_score = options.score_threshold;
  const SegmenterFactory load = [model, options, learned, learned_options] {
    return learned ? LoadLearnedSegmenter(model, learned_options) : LoadSegmenter(model, options);
  };
  load();  // a bad file fails here, with its name, before any frame is decoded
  return load;
}

void StageOptions::Register(OptionRegistry& r, RunOptions* run) {
  RegisterMotionOptions(r, &run->motion, &no_shadow_detection_);
  RegisterSegmenterOptions(r, &model_, &segmenter_);
  r.Add("no_motion", &no_motion_,
        "CNN only: no background subtraction (needs --model; to score the two apart)",
        "--no-motion");
  r.Add("cnn_every", &run->cnn_every,
        "run the CNN on every N-th frame and reuse its masks between (it finds birds that sit "
        "still; background subtraction runs on every frame)");
  r.Add("fusion_overlap", &run->fusion_overlap,
        "a motion and a CNN mask whose overlap, over the smaller area, reaches this are the "
        "same bird");
  r.Add("fusion_prefer", &fusion_prefer_,
        "which mask stands for a bird both found: motion (outlines moving birds closely) or "
        "cnn (DESIGN's rule)");
  RegisterReconstructOptions(r, &method_, &run->reconstruct);
  RegisterTrackerOptions(r, &run->tracker);
}

void StageOptions::ApplyWithoutDetectors(RunOptions* run) {
  run->method = ParseReconstructMethod(method_);
  if (!model_.empty()) spdlog::warn("--model {} is ignored: --detections are given", model_.string());
  run->segmenter = {};
}

void StageOptions::Apply(RunOptions* run) {
  run->motion.detect_shadows = !no_shadow_detection_;
  run->use_motion = !no_motion_;
  run->fusion_prefer = ParseFusionPrefer(fusion_prefer_);
  run->method = ParseReconstructMethod(method_);
  if (model_.empty()) {
    if (no_motion_) ThrowInput("--no-motion needs --model: without either detector nothing is found");
    spdlog::info("no --model given: CNN detection off, background subtraction only");
    run->segmenter = {};
  } else {
    run->segmenter = MakeSegmenterFactory(model_, segmenter_);
    spdlog::info("CNN detection: {}, {}", run->segmenter()->Describe(),
                 no_motion_ ? "alone (--no-motion)" : "fused with background subtraction");
  }
}

}  // namespace aviary::cli

namespace aviary::cli {

void RegisterReconstructOptions(OptionRegistry& r, std::string* method, ReconstructOptions* o) {
  r.Add("method", method, "reconstruction method: pointcloud or stereo");
  r.Add("reconstruct.volume", &o->volume,
        "the aviary box, world metres: xmin, ymin, zmin, xmax, ymax, zmax", "--volume");
  r.Add("reconstruct.volume_margin", &o->volume_margin, "metres added on every side of --volume",
        "--volume-margin");
  r.Add("reconstruct.eps_epi", &o->eps_epi,
        "pointcloud: pixels from a pixel's epipolar line for a match", "--eps-epi");
  r.Add("reconstruct.ghost_radius", &o->ghost_radius,
        "pointcloud: metres to the nearest point of the previous/next frame (ghost filter)",
        "--ghost-radius");
  r.Add("reconstruct.dbscan_eps", &o->dbscan.eps, "pointcloud: DBSCAN eps, metres", "--dbscan-eps");
  r.Add("reconstruct.dbscan_min_samples", &o->dbscan.min_samples,
        "pointcloud: DBSCAN min_samples", "--dbscan-min-samples");
  r.Add("reconstruct.stereo_eps_epi", &o->stereo_eps_epi,
        "stereo: pixels between a centroid and another view's epipolar line", "--stereo-eps-epi");
}

void RegisterTrackerOptions(OptionRegistry& r, TrackerOptions* o) {
  r.Add("track.link_distance", &o->link_distance,
        "LPT: metres from a tracklet's prediction for a candidate to link", "--link-distance");
  r.Add("track.first_link_distance", &o->first_link_distance,
        "LPT: metres for a one-point tracklet's first link", "--first-link-distance");
  r.Add("track.smoothing_sigma", &o->smoothing_sigma, "Gaussian smoothing sigma, frames",
        "--smoothing-sigma");
  r.Add("track.max_gap", &o->max_gap, "re-tracking: longest gap joined, frames", "--max-gap");
  r.Add("track.join_distance", &o->join_distance, "re-tracking: join distance, metres",
        "--join-distance");
  r.Add("track.min_track_frames", &o->min_track_frames, "shorter tracks are dropped, frames",
        "--min-track-frames");
}

}  // namespace aviary::cli
