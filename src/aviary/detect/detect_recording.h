// The detection stage over a recording: streams synchronized frames, runs the detectors of
// every view in parallel (background subtraction and/or a CNN segmenter, fused), and writes
// detections.rle (docs/formats.md).
#pragma once

#include <filesystem>
#include <functional>

#include "aviary/detect/fusion.h"
#include "aviary/detect/held_masks.h"
#include "aviary/detect/motion_detector.h"
#include "aviary/detect/segmenter.h"
#include "aviary/io/recording.h"

namespace aviary {

// The detectors of one recording's views: background subtraction and/or a CNN, fused.
// Shared by DetectRecording and the streaming pipeline (`aviary run`).
struct DetectorOptions {
  MotionDetectorOptions motion;  // its max_pixels caps every mask, after fusion
  // Makes the CNN segmenter of one view (called once per view, in view order, before any
  // frame); empty: no CNN, background subtraction only.
  SegmenterFactory segmenter;
  bool use_motion = true;  // false: the CNN alone (needs `segmenter`), no background models
  double fusion_overlap = 0.5;  // FuseMasks' min_overlap
  FusionPrefer fusion_prefer = FusionPrefer::kMotion;  // FuseMasks' prefer
  // The CNN runs on every cnn_every-th detected frame (the first included) and its masks are
  // reused on the frames between: it is there for birds that sit still, which do not move
  // between its runs, while background subtraction, run on every frame, follows the moving
  // ones. 1: every frame. A CNN costs 100x background subtraction on a CPU (docs/detect.md).
  // 40 (once a second at 40 Hz): what every whole-scene measurement used, with the stale-mask
  // drop below part of the best setting (docs/pipeline.md "The default setting"); the CNN on
  // every frame was never affordable over a whole scene on the CPU.
  int cnn_every = 40;
  // Between the CNN's scheduled runs, a view's CNN is run again at once when the frame has
  // changed inside one of its reused masks: the mean absolute difference (grey levels, the
  // three channels averaged) between the frame and the CNN's last frame over that mask's
  // pixels exceeds this. A reused mask stands for a bird that sat still; when its pixels
  // change the bird has moved (taking off, where background subtraction is blind: the bird
  // was part of the background) and the mask is stale. 0: off (the schedule only).
  double cnn_rerun_change = 0;
  // The cheap answer to the same stale mask: between the CNN's runs, a reused mask whose
  // pixels have changed by more than this (the same measure, against the CNN's frame) is
  // dropped until the CNN runs again. A reused mask is there for a bird that sits still,
  // which background subtraction cannot see; once the pixels change, the bird has moved and
  // background subtraction sees it, while the reused mask would stay on the empty perch as a
  // ghost for up to cnn_every frames. 0: off. 10 grey levels: the value measured (docs/detect.md
  // "Dropping stale CNN masks"), with cnn_drop_max_motion part of the best setting.
  double cnn_drop_change = 10;
  // With cnn_drop_change: a changed reused mask counts towards its drop only while
  // background subtraction's masks of the frame cover at most this share of its pixels.
  // A bird that background subtraction never learnt (it flew through, or landed moments ago)
  // and that moved on leaves its mask on background pixels that no motion mask covers: that
  // mask is stale, a 3D ghost where the bird was at the CNN's last run (a landing bird's ghost
  // a few centimetres behind it). A bird taking off after a long rest was learnt as
  // background: its old pixels are foreground again as it leaves, and its mask, still over
  // it on the first frames of its flight, is kept. 1: the change alone decides. 0.3: measured
  // on the 5-minute scene (docs/detect.md "Stale masks of landing birds").
  double cnn_drop_max_motion = 0.3;
  // With cnn_rerun_change or cnn_drop_change: the change must last this many consecutive
  // frames before the CNN is rerun or the mask dropped. 1: at once. A bird's take-off is the
  // first frame of its motion, when the mask still covers it and background subtraction,
  // which learnt it as background, does not see it yet; a perched bird preening or hopping
  // changes its pixels for a frame or two and stays. A few frames later a bird that left has
  // moved off and background subtraction has it.
  int cnn_change_frames = 1;
  // Masks of birds that landed, held while their pixels stay the same (held_masks.h): off by
  // default (still_frames 0). Needs background subtraction.
  HeldMaskOptions hold;
  // InputError naming the option: a motion option out of range, no detector at all
  // (use_motion false without a segmenter), fusion_overlap outside (0, 1], cnn_every < 1,
  // cnn_rerun_change or cnn_drop_change outside [0, 255], cnn_change_frames < 1,
  // cnn_drop_max_motion outside [0, 1], a hold option out of range, held masks without
  // background subtraction.
  void Check() const;
};

struct DetectRecordingOptions : DetectorOptions {
  long start = 0;    // first frame of interest
  long frames = -1;  // frames to detect from `start`; negative: to the end of the recording
  // When not empty (and a segmenter is on): also writes there, atomically, the CNN masks that
  // went into the fusion on every frame (FrameDetector::Detect's `cnn`), a detections file
  // that RecordedSegmenters (`--cnn-in`) replays.
  std::filesystem::path cnn_out;
};

struct DetectRecordingResult {
  long frames = 0;           // frames written
  long preroll = 0;          // frames fed to the background models before `start`
  long masks = 0;            // masks written, every view together
  long capped_masks = 0;     // of which subsampled by the pixel cap
  long cnn_masks = 0;        // of which from the CNN
  long cnn_runs = 0;         // view-frames the CNN ran on (scheduled and re-runs)
  long cnn_reruns = 0;       // of which re-runs on change (cnn_rerun_change)
  long cnn_stale = 0;        // reused CNN masks dropped by cnn_drop_change (once each)
  long duplicates = 0;       // motion masks dropped as duplicates of a CNN mask
  long held_taken = 0;       // masks of landed birds held (hold.still_frames)
  long held_dropped = 0;     // of which let go when their pixels changed
};

// The number of frames to process from `start` (`frames` < 0: to the end) of a recording
// whose videos have `total` frames; InputError naming --start or --frames when outside it.
long FramesToProcess(const Recording& recording, long total, long start, long frames);
// The cameras of `reader` (its order), with their sizes, as a detections file lists them.
std::vector<DetectionCamera> DetectionCamerasOf(const Recording& recording,
                                                const std::vector<std::string>& names);
// Every camera of the recording, in its order (the order MultiViewReader reads them in).
std::vector<DetectionCamera> DetectionCamerasOf(const Recording& recording);

// The detectors of every view of one recording, frame by frame: background subtraction and/or
// a CNN segmenter per view, fused, capped. Views run in parallel (TBB); each view's models are
// touched by one task at a time and results land in their view's slot, so the output does
// not depend on scheduling. Used by DetectRecording and by the streaming pipeline.
class FrameDetector {
 public:
  // Checks the options (InputError naming one); makes the segmenters, one per view.
  FrameDetector(const DetectorOptions& options, int views);
  // Pre-roll: the background models learn the frame (nothing when use_motion is false).
  void Learn(const std::vector<cv::Mat>& images);
  // The fused masks of every view. `duplicates`: motion masks dropped as CNN duplicates.
  // `cnn`: the CNN masks that went into the fusion, per view (those of this frame's run or the
  // reused ones; empty views without a segmenter), uncapped.
  DetectionFrame Detect(const std::vector<cv::Mat>& images, frame_t frame,
                        long* duplicates = nullptr, DetectionFrame* cnn = nullptr);
  // The CNN backend's Describe(); empty without a segmenter.
  std::string segmenter() const;
  // View-frames the CNN has run on so far (scheduled runs and re-runs on change).
  long cnn_runs() const;
  // Of those, runs on change (cnn_rerun_change).
  long cnn_reruns() const;
  // Reused CNN masks dropped as stale so far (cnn_drop_change), each counted once.
  long cnn_stale() const;
  // Masks of landed birds held so far, and of those let go (HeldMasks).
  long held_taken() const;
  long held_dropped() const;

 private:
  DetectorOptions options_;
  int views_;
  MotionDetector motion_;
  std::vector<std::unique_ptr<InstanceSegmenter>> segmenters_;
  std::vector<HeldMasks> held_;  // per view; empty when hold is off
  std::vector<std::vector<InstanceMask>> cnn_cache_;  // per view, from the last CNN run
  // Per view and cached mask: consecutive frames changed beyond cnn_rerun_change, and beyond
  // cnn_drop_change.
  std::vector<std::vector<int>> rerun_count_, drop_count_;
  std::vector<cv::Mat> cnn_frame_;  // per view, the frame of that run (with either *_change)
  std::vector<long> cnn_runs_;      // per view
  std::vector<long> cnn_reruns_;    // per view, of which on change
  std::vector<long> cnn_stale_;     // per view
  long detected_ = 0;               // Detect() calls so far
};

// Detects the frames start .. start + frames - 1 of `recording` and writes them to `out`
// (atomically: nothing is left behind on failure). Pre-roll: the models first learn the
// `preroll` frames before `start`, fewer when `start` is nearer frame 0: then the first
// frames written show the models' start-up (frame 0 becomes the background, so a bird is
// missed until it leaves the pixels it covered there). Frames that are detected are never
// learned beforehand: that teaches the models the birds themselves. Without background
// subtraction there is no pre-roll. With a segmenter, each view's CNN and motion masks are
// fused (FuseMasks) before the cap. InputError
// for a start or frame count outside the recording. `progress(done, total)` is called after
// each frame when given.
DetectRecordingResult DetectRecording(const Recording& recording, const std::filesystem::path& out,
                                      const DetectRecordingOptions& options,
                                      const std::function<void(long, long)>& progress = {});

}  // namespace aviary
