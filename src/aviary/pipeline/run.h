// `aviary run`: the whole pipeline over a recording, streaming (DESIGN §1, §5):
// synchronized frames -> detection (background subtraction and/or a CNN, fused) ->
// reconstruction (pointcloud or stereo) -> tracking, frame by frame, with every stage's output
// written as it comes. Memory is bounded whatever the recording's length (docs/pipeline.md
// states the bound): a few frame-sets in flight, the reconstructor's one-frame delay, the
// tracker's bounded window. Views are detected in parallel and the stages overlap in a TBB
// pipeline; the output is the same for any number of threads.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "aviary/detect/detect_recording.h"
#include "aviary/geometry/rig.h"
#include "aviary/io/recording.h"
#include "aviary/reconstruct/reconstructor.h"
#include "aviary/track/departures.h"
#include "aviary/track/track.h"

namespace aviary {

struct RunOptions {
  DetectorOptions detect;  // motion.preroll and motion.max_pixels apply to the whole detector
  ReconstructMethod method = ReconstructMethod::kPointcloud;
  ReconstructOptions reconstruct;
  TrackerOptions tracker;  // its fps is replaced by the recording's rate where known
  // Rests, landings and take-offs joined as the tracks come out (RestJoiner; docs/track.md).
  RestOptions rests;
  // Precomputed detections (detections.rle of `aviary detect` or of an earlier run): then
  // nothing is decoded or detected, and frames start..start+frames-1 of the file are
  // reconstructed and tracked. Empty: detect the recording.
  std::filesystem::path detections;
  long start = 0;          // first frame of interest
  long frames = -1;        // frames from `start`; negative: to the end
  int tokens = 0;          // frame-sets in flight in the pipeline; 0: 2 x threads, at least 3
  void Check() const;      // InputError naming the option
};

struct RunProgress {
  long done = 0, total = 0;
  double seconds = 0;  // since the first frame of interest
};

struct RunSummary {
  long frames = 0;       // frame-sets processed after the pre-roll
  long preroll = 0;      // frame-sets learned by the background models first
  long masks = 0;        // instance masks, all views
  long cnn_masks = 0;    // of which from the CNN
  long cnn_runs = 0;     // view-frames the CNN ran on (--cnn-every; 0 with --detections)
  long cnn_stale = 0;    // reused CNN masks dropped as stale (--cnn-drop-change)
  long candidates = 0;   // 3D candidates, all frames
  long cnn_masks_on_occluders = 0;  // CNN masks the 3D stage left out (--occluder-mask-share)
  long tracks = 0;
  long track_points = 0;
  long weak_tracks = 0;  // tracks not written: mostly weak points (--max-weak-share)
  long joined_tracks = 0;  // tracks written as part of an earlier one (RestJoiner)
  // Wall time of the whole run, and the time spent in each stage summed over frames (the
  // stages overlap, so they add up to more than the wall time on several cores). Decoding
  // runs on one thread: decode_seconds is what plain decoding of these frames costs.
  double wall_seconds = 0, decode_seconds = 0, detect_seconds = 0, reconstruct_seconds = 0,
         track_seconds = 0;
  std::string segmenter;  // Describe() of the CNN backend; empty without
};

// Reconstructs and tracks precomputed detections (options.detections); `fps` of the frames.
RunSummary RunFromDetections(const Rig& rig, const RunOptions& options, double fps,
                             const std::filesystem::path& out,
                             const std::function<void(const RunProgress&)>& progress = {});

// Runs the pipeline on `recording` with `rig` (every camera of the recording must be
// calibrated, by name) and writes into the new directory `out` (AtomicDirectory: it appears
// complete or not at all): detections.rle (unless options.detections), candidates.csv,
// tracks.csv, tracks_mot3d.txt (docs/formats.md) and summary.json. `progress` is called after
// each frame of interest.
RunSummary RunPipeline(const Recording& recording, const Rig& rig, const RunOptions& options,
                       const std::filesystem::path& out,
                       const std::function<void(const RunProgress&)>& progress = {});

// summary.json's contents.
std::string RunSummaryJson(const RunSummary& summary);

}  // namespace aviary
