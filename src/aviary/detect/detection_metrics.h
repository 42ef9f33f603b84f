// Detection metrics: instance masks scored against per-view truth instance maps (0 = no bird,
// k + 1 = bird k) by mask IoU, split by the birds' state (perched vs flying) so that the
// complementary roles of the motion and CNN detectors are visible. Definitions:
// docs/detect.md, "Metrics".
#pragma once

#include <array>
#include <iterator>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "aviary/detect/masks.h"

namespace aviary {

enum class BirdState { kPerched, kFlying };

struct DetectionEvalOptions {
  double iou = 0.5;     // least mask IoU for a mask and a truth instance to match
  int min_pixels = 20;  // a bird counts as truth in a view when it has this many visible pixels
  // The mask sources scored, comma-separated (motion, cnn, shadow, held); the others are ignored,
  // as if the detector had not made them.
  std::string sources = "motion,cnn,shadow,held";
  // Score the masks as the 3D stage sees them: each view's shadow masks merged into the motion
  // masks they touch first (JoinShadowMasks, kShadowJoinGap), before --sources applies.
  bool join_shadows = false;

  void Check() const;  // InputError naming --iou / --min-pixels / --sources
  // Per InstanceMask::Source, whether `sources` names it (InputError naming --sources for a
  // name that is not a source).
  std::array<bool, std::size(kMaskSources)> ScoredSources() const;
};

// Why the birds that no mask matched were missed, judged by the mask that overlaps each bird
// most (docs/detect.md, "Metrics"), in this order:
struct MissCounts {
  long unseen = 0;     // no mask covers a tenth of the bird
  long taken = 0;      // that mask's IoU passes, but it matched another bird (--iou under 0.5)
  long merged = 0;     // a fifth or more of that mask lies on other birds (neighbours in one)
  long fragment = 0;   // it covers under half of the bird (pieces of it, or a part)
  long oversized = 0;  // it covers half or more, but spills onto the background (a shadow
                       // joined, motion blur, an occluder bridged by the clean-up)
  long total() const { return unseen + taken + merged + fragment + oversized; }
  MissCounts& operator+=(const MissCounts& other);
};

struct DetectionCounts {
  long truths = 0;   // truth instances (birds with >= min_pixels visible pixels)
  long found = 0;    // of which matched by a mask
  long masks = 0;    // masks scored (matched + false)
  long matched = 0;  // of which matched to a truth instance
  MissCounts misses; // the truths - found birds missed, by why
  double precision() const { return masks > 0 ? double(matched) / masks : 0; }
  double recall() const { return truths > 0 ? double(found) / truths : 0; }
  DetectionCounts& operator+=(const DetectionCounts& other);
};

// The birds' visible sizes the figures are also split by: a bird with A visible pixels in a
// view (A >= min_pixels) falls in size bin b where kSizeBinEdges[b - 1] <= A < kSizeBinEdges[b]
// (bin 0 below 50 pixels, the last one 1600 and more). How small a bird a view sees decides
// much of what a segmenter gets right (docs/detect.md, "Metrics").
inline constexpr std::array<long, 6> kSizeBinEdges = {50, 100, 200, 400, 800, 1600};
inline constexpr int kSizeBins = static_cast<int>(kSizeBinEdges.size()) + 1;
int SizeBin(long visible_pixels);

// Counts of one size bin, by the birds' state.
struct SizeBinCounts {
  DetectionCounts perched, flying;
};

// One bird in one view over the frames scored: in a scene of perched birds a handful of these
// (a bird seen small, or behind another) decide most of the misses.
struct BirdViewCounts {
  int view = 0, bird = 0;
  long truths = 0;          // frames where the bird is a truth in the view
  long perched = 0;         // of which perched (hopping, floor)
  long found = 0;           // of which matched by a mask
  long visible_pixels = 0;  // summed over the truths (mean = visible_pixels / truths)
  MissCounts misses;
};

struct DetectionEvaluation {
  DetectionCounts overall, perched, flying;
  std::vector<DetectionCounts> per_view;
  // By the visible size of the bird (kSizeBinEdges): its truths, finds and misses, and the
  // masks counted for it (a mask counts towards the bird it matched or overlaps most).
  std::array<SizeBinCounts, kSizeBins> by_size;
  std::vector<BirdViewCounts> per_bird_view;  // by (view, bird), every pair that was a truth
  long view_frames = 0;
  long ignored_masks = 0;  // unmatched masks over a bird below min_pixels: neither right nor wrong
};

// Mask IoU of `mask` (a step-s subsampled mask counts each kept pixel as its s x s block,
// clipped to the image) with every instance of `ids`: the overlaps per instance id and the
// mask's (expanded) area.
struct MaskOverlap {
  long area = 0;
  std::vector<std::pair<int, long>> by_id;  // (id >= 1, overlapping pixels), ids ascending
};
MaskOverlap OverlapWithInstances(const InstanceMask& mask, const cv::Mat& ids);

class DetectionEvaluator {
 public:
  DetectionEvaluator(const DetectionEvalOptions& options, int views);
  // Scores one view-frame. `ids`: CV_8UC1 instance map; `state(k)`: bird k's state at this
  // frame. Truth instances are matched one-to-one to masks greedily by decreasing IoU
  // (>= options.iou). A mask counts towards the state of the bird it overlaps most; a mask
  // overlapping no bird counts only overall and per view.
  void Add(int view, const cv::Mat& ids, const std::vector<InstanceMask>& masks,
           const std::function<BirdState(int bird)>& state);
  const DetectionEvaluation& result() const { return result_; }

 private:
  BirdViewCounts& BirdView(int view, int bird);

  DetectionEvalOptions options_;
  DetectionEvaluation result_;
};

}  // namespace aviary
