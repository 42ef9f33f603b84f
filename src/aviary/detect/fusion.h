// Fusion of the two detectors' masks (DESIGN §4 detect): the union of the background
// subtraction's and the CNN's instances without duplicates, then the per-mask pixel cap.
// Rules and why: docs/detect.md ("Fusion").
#pragma once

#include <vector>

#include "aviary/detect/masks.h"

namespace aviary {

// |a ∩ b| / min(|a|, |b|), in [0, 1]; 0 when either is empty. A subsampled mask (step s > 1)
// counts each kept pixel as the s x s block whose top-left corner it is (as the evaluation
// does), not clipped to the image (fusion does not know its size): its area is kept * s².
double OverlapOverSmaller(const InstanceMask& a, const InstanceMask& b);

struct FusionResult {
  std::vector<InstanceMask> masks;  // the CNN's, in their order, then the motion masks kept
  long duplicates = 0;              // motion masks dropped as duplicates of a CNN mask
};

// Every CNN mask is kept; a motion mask is dropped when its overlap over the smaller area
// with any CNN mask is >= `min_overlap` (0.5: DESIGN's rule), else kept. Masks of one source
// are not compared with each other (motion masks are disjoint components; overlapping CNN
// instances are the model's call). Then CapMaskPixels(max_pixels) on every mask.
FusionResult FuseMasks(std::vector<InstanceMask> cnn, std::vector<InstanceMask> motion,
                       int max_pixels, double min_overlap = 0.5);

}  // namespace aviary
