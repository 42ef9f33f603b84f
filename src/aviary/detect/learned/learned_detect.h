// A stop-gap detection stage with the learned segmenter, until the general CNN fusion of
// `aviary detect --model` lands: the segmenter's masks alone, or fused with background
// subtraction's by a simple overlap rule (below). It will be replaced by that fusion.
#pragma once

#include <filesystem>
#include <functional>

#include "aviary/detect/detect_recording.h"
#include "aviary/detect/segmenter.h"

namespace aviary {

struct LearnedDetectOptions {
  DetectRecordingOptions recording;  // frames, pre-roll and the motion detector's options
  bool fuse = true;   // false: CNN masks only (no background subtraction at all)
  // A motion mask joins the output only when no CNN mask already covers this share of it.
  double covered_fraction = 0.5;
};

// Like DetectRecording, with `segment` (one segmenter, used from this thread only) run on
// every view of every frame. Fusion: every CNN mask is kept; a motion mask is added when
// less than covered_fraction of its pixels lie under CNN masks of the same view (so a flying
// bird the network missed is still found, and a bird both found is written once, as the
// network's mask). Every mask is then capped at motion.max_pixels.
DetectRecordingResult DetectRecordingLearned(const Recording& recording,
                                             const std::filesystem::path& out,
                                             const LearnedDetectOptions& options,
                                             InstanceSegmenter& segmenter,
                                             const std::function<void(long, long)>& progress = {});

// The overlap rule above, for one view (tests).
std::vector<InstanceMask> FuseMasks(std::vector<InstanceMask> cnn,
                                    const std::vector<InstanceMask>& motion,
                                    double covered_fraction, cv::Size image_size);

}  // namespace aviary
