// Fusion of the two detectors' masks (DESIGN §4 detect): the union of the background
// subtraction's and the CNN's instances without duplicates, then the per-mask pixel cap.
// Rules and why: docs/detect.md ("Fusion").
#pragma once

#include <string>
#include <vector>

#include "aviary/detect/masks.h"

namespace aviary {

// |a ∩ b| / min(|a|, |b|), in [0, 1]; 0 when either is empty. A subsampled mask (step s > 1)
// counts each kept pixel as the s x s block whose top-left corner it is (as the evaluation
// does), not clipped to the image (fusion does not know its size): its area is kept * s².
double OverlapOverSmaller(const InstanceMask& a, const InstanceMask& b);

// Which mask stands for a bird both detectors found. DESIGN §4 says the CNN's; measured with
// the learned segmenter (docs/detect.md, "Fusion"), its masks of flying birds are blurred and
// bloated while background subtraction outlines a moving bird closely, so keeping the CNN
// mask lost a quarter of the flying birds at IoU 0.5 (recall 0.977 -> 0.739). The default
// keeps the motion mask; `kCnn` is DESIGN's rule.
enum class FusionPrefer { kMotion, kCnn };
const char* ToString(FusionPrefer prefer);
FusionPrefer ParseFusionPrefer(const std::string& name);  // "motion" | "cnn"; InputError else

struct FusionResult {
  // kCnn: the CNN's masks, in their order, then the motion masks kept; kMotion: the motion
  // masks, in their order, then the CNN masks kept.
  std::vector<InstanceMask> masks;
  long duplicates = 0;  // masks of the other detector dropped as duplicates
};

// Every mask of the preferred detector is kept; a mask of the other is dropped when its
// overlap over the smaller area with any preferred mask is >= `min_overlap` (0.5: DESIGN's
// rule), else kept. Masks of one source are not compared with each other (motion masks are
// disjoint components; overlapping CNN instances are the model's call). Then
// CapMaskPixels(max_pixels) on every mask.
FusionResult FuseMasks(std::vector<InstanceMask> cnn, std::vector<InstanceMask> motion,
                       int max_pixels, double min_overlap = 0.5,
                       FusionPrefer prefer = FusionPrefer::kCnn);

}  // namespace aviary
