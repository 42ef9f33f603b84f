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
  // A CNN mask is replaced by a motion mask that has this share of its pixels under it.
  double covered_fraction = 0.5;
};

// Like DetectRecording, with `segment` (one segmenter, used from this thread only) run on
// every view of every frame. Fusion: every motion mask is kept (background subtraction
// outlines what moves well: flying precision and recall ~0.95, docs/detect.md); a CNN mask is
// kept unless some motion mask has covered_fraction of its pixels under it (then the bird
// moves and the motion mask stands for it). CNN masks of birds that sit still, where
// background subtraction finds nothing, are kept. Every mask is then capped at
// motion.max_pixels.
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
