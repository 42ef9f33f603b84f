#include "aviary/cli/stage_options.h"

#include <spdlog/spdlog.h>

#include "aviary/cli/command.h"
#include "aviary/detect/learned/learned_segmenter.h"

#include "aviary/util/error.h"

namespace aviary::cli {

void MotionFlags::Apply(MotionDetectorOptions* m) const {
  m->detect_shadows = !no_shadow_detection;
  m->shadow_masks = !no_shadow_masks;
  if (input == "colour") {
    m->colour = true;
  } else if (input == "grey") {
    m->colour = false;
  } else {
    ThrowInput("--background-input must be colour or grey (got '{}')", input);
  }
}

void RegisterMotionOptions(OptionRegistry& r, MotionDetectorOptions* m, MotionFlags* flags) {
  r.Add("preroll", &m->preroll,
        "frames before --start that the background models learn first (fewer when --start "
        "is smaller; none from frame 0)");
  r.Add("motion.history", &m->history, "MOG2 history, frames", "--history");
  r.Add("motion.var_threshold", &m->var_threshold,
        "MOG2 squared Mahalanobis distance to the background model", "--var-threshold");
  r.Add("motion.weak_var_threshold", &m->weak_var_threshold,
        "hysteresis: MOG2's foreground also at this lower threshold (the same model); its "
        "components that touch the strict foreground's are kept (low-contrast birds found "
        "whole; 0: off)",
        "--weak-var-threshold");
  // A flag that turns the default off: boolean options are flags that can only be set.
  r.Add("motion.no_shadow_detection", &flags->no_shadow_detection,
        "turn MOG2's shadow detection off (shadows then count as foreground)",
        "--no-shadow-detection");
  r.Add("motion.no_shadow_masks", &flags->no_shadow_masks,
        "drop MOG2's shadow pixels instead of making them masks of their own (source "
        "shadow: shadows, and the camouflaged birds MOG2 takes for shadows, which the 3D "
        "stage merges into the motion masks they touch)",
        "--no-shadow-masks");
  r.Add("motion.shadow_join_share", &m->shadow_join_share,
        "a shadow component whose surroundings lie at least this share on the foreground "
        "joins the foreground (a camouflaged bird's shadow-labelled patches; 0: off)",
        "--shadow-join-share");
  r.Add("motion.ghost_still_frames", &m->ghost_still_frames,
        "ghosts: foreground pixels unchanged over this many frames whose outline has the "
        "model's edges and not the frame's (the seat a learnt bird left) are learnt at once "
        "and leave the foreground (0: off)",
        "--ghost-still-frames");
  r.Add("motion.ghost_edge_ratio", &m->ghost_edge_ratio,
        "with --ghost-still-frames: a still component is a ghost when the model's edges along "
        "its outline are at least this many times the frame's",
        "--ghost-edge-ratio");
  r.Add("motion.input", &flags->input,
        "what MOG2 models: colour (the BGR frame) or grey (its grey conversion; MOG2's shadow "
        "test then takes every darker pixel for a shadow)",
        "--background-input");
  r.Add("motion.learning_rate", &m->learning_rate,
        "MOG2 learning rate per frame (negative: automatic, 1 / min(2 x frames, history))",
        "--learning-rate");
  r.Add("motion.downscale", &m->downscale,
        "background subtraction on the frame shrunk this many times (masks scaled back up; "
        "downscale^2 times fewer pixels to model; --open-size and --close-size apply at the "
        "reduced size; 1: off)",
        "--motion-downscale");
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
  r.Add("cnn.score_threshold", &c->score_threshold,
        "CNN instances scored below are dropped (0: the model's own: a .pt's stored score "
        "threshold, 0.5 for .onnx and .pb; with --cnn-in, every recorded mask)",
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
  r.Add("cnn.segnet_threshold", &c->segnet_threshold,
        "learned segmenter (.pt): bird-pixel probability threshold (0: the model's own)",
        "--segnet-threshold");
  r.Add("cnn.segnet_core_threshold", &c->segnet_core_threshold,
        "learned segmenter (.pt): core (instance seed) probability threshold (0: the model's "
        "own)",
        "--segnet-core-threshold");
  r.Add("cnn.segnet_min_area", &c->segnet_min_area,
        "learned segmenter (.pt): smallest instance kept, pixels (0: the model's own)",
        "--segnet-min-area");
  r.Add("cnn.segnet_flip", &c->segnet_flip,
        "learned segmenter (.pt): average the network's maps on the frame and on its mirror "
        "image (twice the network's time)",
        "--segnet-flip");
  r.Add("cnn.segnet_ensemble", &c->segnet_ensemble,
        "learned segmenter (.pt): more model files, comma-separated, whose maps are averaged "
        "with --model's (an ensemble of training seeds; each adds the network's time)",
        "--segnet-ensemble");
  r.Add("cnn.max_elongation", &c->max_elongation,
        "CNN instances more elongated than this (sqrt of their pixel covariance's eigenvalue "
        "ratio: perches and poles are bars, birds are compact) are dropped (0: none)",
        "--cnn-max-elongation");
  r.Add("cnn.opening", &c->opening,
        "open each CNN instance by a disc of this share of its largest inscribed radius and keep "
        "each piece left as an instance: cuts off the perch or pole a mask spilled onto, splits "
        "thin joins (0: off; before --cnn-max-elongation)",
        "--cnn-opening");
}

void RegisterFusionOptions(OptionRegistry& r, DetectorOptions* d, bool* no_motion,
                           std::string* fusion_prefer) {
  r.Add("no_motion", no_motion,
        "CNN only: no background subtraction (needs --model; to score the two apart)",
        "--no-motion");
  r.Add("cnn_every", &d->cnn_every,
        "run the CNN on every N-th frame and reuse its masks between (it finds birds that sit "
        "still; background subtraction runs on every frame)");
  r.Add("cnn_rerun_change", &d->cnn_rerun_change,
        "between --cnn-every runs, run a view's CNN again when the frame's mean absolute "
        "change inside one of its reused masks exceeds this many grey levels (the bird moved; "
        "0: off)");
  r.Add("cnn_drop_change", &d->cnn_drop_change,
        "between --cnn-every runs, drop a reused CNN mask once the frame's mean absolute "
        "change inside it exceeds this many grey levels (the bird left; background "
        "subtraction sees it moving; 0: off)");
  r.Add("cnn_drop_max_motion", &d->cnn_drop_max_motion,
        "with --cnn-drop-change: a changed reused CNN mask is dropped only while background "
        "subtraction's masks cover at most this share of it (a bird it never learnt that moved "
        "on; one taking off after a long rest keeps its mask; 1: the change alone decides)");
  r.Add("cnn_change_frames", &d->cnn_change_frames,
        "with --cnn-rerun-change or --cnn-drop-change: act only once the change has lasted "
        "this many consecutive frames (1: at once; a take-off frame or a preening bird keeps "
        "its mask)");
  r.Add("hold.still_frames", &d->hold.still_frames,
        "hold the mask of a bird background subtraction saw land: a motion mask that travelled "
        "and then stayed put this many frames is given out (source held) until its pixels "
        "change (0: off)",
        "--hold-still-frames");
  r.Add("hold.still_pixels", &d->hold.still_pixels,
        "with --hold-still-frames: most pixels a mask's centroid may move in a frame and count "
        "as put",
        "--hold-still-pixels");
  r.Add("hold.min_travel", &d->hold.min_travel,
        "with --hold-still-frames: how far a mask must have come before it stayed put, in its "
        "own sizes (square root of its area; the perch a departing bird uncovers did not move)",
        "--hold-min-travel");
  r.Add("hold.travel_frames", &d->hold.travel_frames,
        "with --hold-still-frames: --hold-min-travel is measured over this many frames before "
        "the mask stayed put (a landing bird flies in fast; a shadow's edge creeps)",
        "--hold-travel-frames");
  r.Add("hold.min_area", &d->hold.min_area,
        "with --hold-still-frames: smallest mask held, pixels", "--hold-min-area");
  r.Add("hold.max_elongation", &d->hold.max_elongation,
        "with --hold-still-frames: most elongated mask held (length-to-width ratio; the edge of "
        "a shadow creeping with the sun is a thin strip)",
        "--hold-max-elongation");
  r.Add("hold.change", &d->hold.change,
        "with --hold-still-frames: a held mask is let go once the frame's mean absolute change "
        "inside it exceeds this many grey levels (the bird left)",
        "--hold-change");
  r.Add("hold.change_frames", &d->hold.change_frames,
        "with --hold-still-frames: the change must last this many consecutive frames before "
        "a held mask is let go (a bird flying past in front keeps the held one)",
        "--hold-change-frames");
  r.Add("hold.max", &d->hold.max_held,
        "with --hold-still-frames: most masks held per view (the oldest is let go first)",
        "--hold-max");
  r.Add("fusion_overlap", &d->fusion_overlap,
        "a motion and a CNN mask whose overlap, over the smaller area, reaches this are the "
        "same bird");
  r.Add("fusion_prefer", fusion_prefer,
        "which mask stands for a bird both found: motion (outlines moving birds closely) or "
        "cnn (DESIGN's rule)");
}

SegmenterFactory MakeSegmenterFactory(const std::filesystem::path& model,
                                      const SegmenterOptions& options, std::string* description,
                                      double* score_threshold) {
  options.Check();
  const bool learned = model.extension() == ".pt";
  if (options.segnet_flip && !learned) {
    ThrowInput("--segnet-flip: {} is not a learned segmenter (.pt); the OpenCV DNN backends "
               "run the model as it is",
               model.string());
  }
  if (!options.segnet_ensemble.empty() && !learned) {
    ThrowInput("--segnet-ensemble: {} is not a learned segmenter (.pt); only learned "
               "segmenters' maps are averaged",
               model.string());
  }
  LearnedSegmenterOptions learned_options;
  for (const std::string& file : CommaList("--segnet-ensemble", options.segnet_ensemble)) {
    learned_options.ensemble.emplace_back(file);
  }
  learned_options.threads = options.threads;
  learned_options.min_score = options.score_threshold;
  learned_options.threshold = options.segnet_threshold;
  learned_options.core_threshold = options.segnet_core_threshold;
  learned_options.min_area = options.segnet_min_area;
  learned_options.flip = options.segnet_flip;
  const SegmenterFactory load = [model, options, learned, learned_options] {
    return WithShapeFilter(
        learned ? LoadLearnedSegmenter(model, learned_options) : LoadSegmenter(model, options),
        options.max_elongation, options.opening);
  };
  // A bad file fails here, with its name, before any frame is decoded.
  const std::unique_ptr<InstanceSegmenter> probe = load();
  if (description != nullptr) *description = probe->Describe();
  if (score_threshold != nullptr) {
    // What the loaders make of 0 (the model's own), read once the probe has checked the file.
    *score_threshold = options.score_threshold > 0 ? options.score_threshold
                       : learned                   ? ReadLearnedModelInfo(model).min_score
                                                   : kDnnScoreThreshold;
  }
  return load;
}

void StageOptions::Register(OptionRegistry& r, RunOptions* run) {
  RegisterMotionOptions(r, &run->detect.motion, &motion_flags_);
  RegisterSegmenterOptions(r, &model_, &segmenter_);
  RegisterFusionOptions(r, &run->detect, &no_motion_, &fusion_prefer_);
  r.Add("method", &method_, "pointcloud (the paper's) or stereo (mask centroids, Ling et al. 2018)");
  RegisterReconstructOptions(r, &run->reconstruct, "reconstruct.");
  RegisterTrackerOptions(r, &run->tracker, "track.");
  RegisterRestOptions(r, &run->rests, "track.");
}

void StageOptions::ApplyWithoutDetectors(RunOptions* run) {
  run->method = ParseReconstructMethod(method_);
  if (!model_.empty()) spdlog::warn("--model {} is ignored: detections or candidates are given", model_.string());
  run->detect.segmenter = {};
}

void StageOptions::Apply(RunOptions* run) {
  motion_flags_.Apply(&run->detect.motion);
  run->detect.use_motion = !no_motion_;
  run->detect.fusion_prefer = ParseFusionPrefer(fusion_prefer_);
  run->method = ParseReconstructMethod(method_);
  if (model_.empty()) {
    spdlog::info("no --model given: CNN detection off, background subtraction only");
    run->detect.segmenter = {};
  } else {
    std::string backend;
    double score = 0;
    run->detect.segmenter = MakeSegmenterFactory(model_, segmenter_, &backend, &score);
    spdlog::info("CNN detection: {} (score >= {}), {}", backend, score,
                 no_motion_ ? "alone (--no-motion)" : "fused with background subtraction");
  }
}

}  // namespace aviary::cli

namespace aviary::cli {

namespace {

// Adds `prefix + key` with the flag of `key` alone: the stage's own command uses bare keys,
// commands running several stages prefix them (its --config sections), and the flags are
// the same everywhere.
template <typename T>
void AddStage(OptionRegistry& r, const std::string& prefix, const std::string& key, T* field,
              std::string help, std::string flag = "") {
  if (flag.empty()) {
    flag = "--" + key;
    for (char& c : flag) {
      if (c == '_' || c == '.') c = '-';
    }
  }
  r.Add(prefix + key, field, std::move(help), prefix.empty() && flag == "--" + key ? "" : flag);
}

}  // namespace

void RegisterReconstructOptions(OptionRegistry& r, ReconstructOptions* o,
                                const std::string& prefix) {
  const std::string& p = prefix;
  AddStage(r, p, "volume", &o->volume, "aviary box xmin,ymin,zmin,xmax,ymax,zmax (m)");
  AddStage(r, p, "volume_margin", &o->volume_margin, "margin around --volume (m)");
  AddStage(r, p, "surface_margin", &o->surface_margin,
           "drop points this near (m) the faces of --volume: floor, walls, ceiling, where "
           "shadows lie (0: off)");
  AddStage(r, p, "separate_shadows", &o->separate_shadows,
           "keep shadow masks apart from the motion masks they touch (by default they are "
           "merged into them before reconstruction)");
  AddStage(r, p, "min_confirming_views", &o->min_confirming_views,
           "third views (seeing the point) that must find it on an active pixel");
  AddStage(r, p, "max_vetoes", &o->max_vetoes,
           "third views seeing the point on an inactive pixel that a point survives (pointcloud)");
  AddStage(r, p, "confirmations_per_veto", &o->confirmations_per_veto,
           "pointcloud: extra confirmations a point needs for each veto");
  AddStage(r, p, "veto_margin", &o->veto_margin,
           "pointcloud: a third view inactive at the point but this near (px) an active pixel "
           "abstains instead of vetoing (0: off)");
  AddStage(r, p, "occluders", &o->occluders,
           "pointcloud: occluders file (poles, perches, trays; aviary simulate writes "
           "DATASET/occluders.toml): a third view whose line of sight to the point passes "
           "through one abstains instead of vetoing");
  AddStage(r, p, "occluder_margin", &o->occluder_margin,
           "pointcloud: with --occluders, grow every occluder by this much (m), and count a "
           "sight line as hidden only when it enters one this far before the point");
  AddStage(r, p, "occluder_mask_share", &o->occluder_mask_share,
           "pointcloud: with --occluders, leave out the CNN masks with at least this share of "
           "their pixels on the occluders' silhouette (perches the network takes for birds; "
           "0: off)");
  AddStage(r, p, "occluded_pair_views", &o->occluded_pair_views,
           "pointcloud: with --occluders, keep a point no third view confirms or vetoes when "
           "at least this many views that see it have their sight line through an occluder "
           "(0: off)");
  AddStage(r, p, "weak_max_vetoes", &o->weak_max_vetoes,
           "pointcloud: keep points that fail the trifocal check but have the confirmations "
           "and at most this many vetoes, as weak points counted per candidate (0: off)");
  AddStage(r, p, "weak_joint", &o->weak_joint,
           "pointcloud: cluster weak points together with strong ones (before 2026-12-18; by "
           "default they are clustered apart and add only candidates away from strong ones)");
  AddStage(r, p, "eps_epi", &o->eps_epi,
           "pointcloud: largest distance of q to p's epipolar line (px)");
  AddStage(r, p, "max_samples_per_mask", &o->max_samples_per_mask,
           "pointcloud: pixels p of a mask tried per mask pair");
  AddStage(r, p, "few_view_samples", &o->few_view_samples,
           "pointcloud: pixels p per mask pair where the masks' centre rays cross at a place "
           "at most three views see (a bird with few mask pairs; <= --max-samples-per-mask: "
           "off)");
  AddStage(r, p, "max_matches_per_pixel", &o->max_matches_per_pixel,
           "pointcloud: pixels q kept per p, evenly spaced along the epipolar line");
  AddStage(r, p, "ghost_radius", &o->ghost_radius,
           "pointcloud: a point with no point of the previous or next frame this near is a "
           "ghost (m)");
  AddStage(r, p, "dbscan.eps", &o->dbscan.eps, "pointcloud: DBSCAN neighbourhood radius (m)",
           "--dbscan-eps");
  AddStage(r, p, "dbscan.min_samples", &o->dbscan.min_samples,
           "pointcloud: DBSCAN points within eps (itself included) of a core point",
           "--dbscan-min-samples");
  AddStage(r, p, "min_cluster_points", &o->min_cluster_points, "pointcloud: smallest cluster kept");
  AddStage(r, p, "split_extent", &o->split_extent,
           "pointcloud: a cluster wider than this (m) is clustered again with half the eps");
  AddStage(r, p, "split_depth", &o->split_depth,
           "pointcloud: how many times a cluster may be split");
  AddStage(r, p, "halve_extent", &o->halve_extent,
           "pointcloud: a cluster still longer than this (m) after the finer clusterings is cut "
           "in two along its principal axis (two perched birds whose clouds touch; 0: off)");
  AddStage(r, p, "halve_mask_views", &o->halve_mask_views,
           "pointcloud: with --halve-extent, cut only where the halves' points come mostly "
           "from different masks in at least this many views (0: any cut)");
  AddStage(r, p, "halve_floor", &o->halve_floor,
           "pointcloud: with --halve-extent, leave the clusters with a point this near (m) "
           "the floor uncut (0: off)");
  AddStage(r, p, "split_shave", &o->split_shave,
           "pointcloud: a split drops the points the finer clustering leaves out (before "
           "2026-12-21; by default they join the part with their nearest point)");
  AddStage(r, p, "pair_share", &o->pair_share,
           "pointcloud: a mask pair's points must be this share of the most either mask shares "
           "with a mask of the other view (0: off)");
  AddStage(r, p, "mask_split_views", &o->mask_split_views,
           "pointcloud: views that must see a cluster's parts as different masks to split it "
           "by them (0: never)");
  AddStage(r, p, "mask_merge_distance", &o->mask_merge_distance,
           "pointcloud: clusters this near (m) made of the same masks are merged (0: never)");
  AddStage(r, p, "min_own_views", &o->min_own_views,
           "pointcloud: views in which a cluster must hold the most points of some mask to be "
           "kept (0: off)");
  AddStage(r, p, "own_share", &o->own_share,
           "pointcloud: a cluster owns a mask when it holds this share of the points of the "
           "mask's largest cluster");
  AddStage(r, p, "explained_views", &o->explained_views,
           "pointcloud: drop a cluster with points in at least this many views whose most used "
           "mask in each is a larger cluster's most used mask there (0: off)");
  AddStage(r, p, "crossing_shared_views", &o->crossing_shared_views,
           "pointcloud: drop a cluster when a larger one has the same most used mask in this "
           "many of the views both use and a different one in at most one (a crossing beside "
           "a bird, or a piece of it; 0: off)");
  AddStage(r, p, "stereo_eps_epi", &o->stereo_eps_epi,
           "stereo: largest mean distance between centroids and each other's epipolar lines (px)");
  AddStage(r, p, "stereo_max_reprojection", &o->stereo_max_reprojection,
           "stereo: a third view's centroid within this of the projection confirms (px)");
  AddStage(r, p, "threads", &o->threads,
           "threads over camera pairs within a frame (0: all cores)",
           prefix.empty() ? "" : "--reconstruct-threads");
}

void RegisterTrackerOptions(OptionRegistry& r, TrackerOptions* o, const std::string& prefix) {
  const std::string& p = prefix;
  AddStage(r, p, "link_distance", &o->link_distance,
           "LPT: largest distance (m) from a tracklet's predicted position to a candidate it "
           "links");
  AddStage(r, p, "first_link_distance", &o->first_link_distance,
           "LPT: largest distance (m) for a one-point tracklet's Hungarian link");
  AddStage(r, p, "smoothing_sigma", &o->smoothing_sigma,
           "Gaussian smoothing of positions and velocities, sigma in frames");
  AddStage(r, p, "min_tracklet_points", &o->min_tracklet_points,
           "tracklets with fewer points are dropped before re-tracking");
  AddStage(r, p, "max_gap", &o->max_gap,
           "re-tracking: most missing frames between joined tracklets");
  AddStage(r, p, "join_distance", &o->join_distance,
           "re-tracking: largest distance (m) between the projections of a joined end and start");
  AddStage(r, p, "join_distance_per_frame", &o->join_distance_per_frame,
           "re-tracking: added to --join-distance per missing frame (m)");
  AddStage(r, p, "join_max_speed_change", &o->join_max_speed_change,
           "re-tracking: largest velocity difference (m/s) between a joined end and start");
  AddStage(r, p, "min_track_frames", &o->min_track_frames,
           "tracks spanning fewer frames are dropped");
  AddStage(r, p, "extend_start", &o->extend_start,
           "a track beginning within this many frames of the first frame is followed back "
           "through the candidates to it, and held where none is near (0: off)");
  AddStage(r, p, "max_weak_share", &o->max_weak_share,
           "tracks whose candidates' points are more than this share weak points "
           "(--weak-max-vetoes) are not output (1: keep all)");
}

void RegisterRestOptions(OptionRegistry& r, RestOptions* o, const std::string& prefix) {
  const std::string& p = prefix;
  AddStage(r, p, "rest_gap", &o->max_gap,
           "rests: a track beginning within --rest-distance of where another ended, up to this "
           "many frames later, is the same bird resumed after a pause (0: off; docs/track.md)");
  AddStage(r, p, "rest_distance", &o->distance,
           "rests: the greatest distance between the end and the later start, metres");
  AddStage(r, p, "flight_gap", &o->flight_gap,
           "landings and take-offs: a track ending in flight and one beginning still up to this "
           "many frames later ahead on its line of flight (or the reverse) are one bird (0: "
           "off; docs/track.md)");
  AddStage(r, p, "flight_lateral", &o->flight_lateral,
           "landings and take-offs: the greatest distance of the still end from the line of "
           "flight (stop-overs: between the two lines), metres");
  AddStage(r, p, "flight_speed", &o->flight_speed,
           "landings, take-offs, stop-overs: a flying end moves at least this fast, m/s");
  AddStage(r, p, "still_share", &o->still_share,
           "landings and take-offs: the still end moves at most this share of the flying end's "
           "speed");
  AddStage(r, p, "stopover_gap", &o->stopover_gap,
           "stop-overs: a track ending in flight and one beginning in flight up to this many "
           "frames later whose lines of flight meet are one bird (a pause nobody saw between "
           "two legs of a trip; 0: off; docs/track.md)");
  AddStage(r, p, "flight_reach", &o->flight_reach,
           "landings and take-offs: the still end lies at most this many times (flying speed x "
           "time between) along the line of flight (plus --flight-lateral; stop-overs: each "
           "end's way to where the lines meet)");
}

}  // namespace aviary::cli
