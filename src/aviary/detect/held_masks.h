// Holding the masks of birds that landed (docs/detect.md "Held masks"). Background
// subtraction sees a bird that flies in and lands, and loses it about a second later, once its
// model has learnt the still bird as background (MOG2 at history 500: a new colour is
// background when its weight passes 0.1, after ln 0.9 / ln(1 - 1/500) = 53 frames). The
// memory follows each view's motion masks from frame to frame; one that arrived from
// elsewhere (it travelled at least its own size) and then stayed put for a few frames is a
// bird that landed: its mask is held, with the frame's pixels under it, and given out on every
// later frame (source kHeld) until those pixels change: the bird took off or moved. A mask that
// appeared where it stays (the perch a departing bird uncovers, a lighting change) has not
// travelled and is never held; a mask less than half its track's last area is a piece of a
// split blob and counts its travel from there. Nothing here is learnt: a hand-written tracker
// of connected components, because no library follows a background model's blobs for this.
#pragma once

#include <deque>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "aviary/detect/masks.h"

namespace aviary {

struct HeldMaskOptions {
  // Frames a travelled motion mask must stay put (centroid within still_pixels of the last
  // frame's, area within a quarter) before it is held. 0: off (nothing is held).
  int still_frames = 0;
  double still_pixels = 1.0;
  // How far the mask must have come in the travel_frames before it stayed put (or since its
  // track began, if later), in the mask's own sizes (square root of its area): a landing bird
  // flew in, a departing bird's ghost did not move, a shadow's edge creeps. A track whose mask
  // falls below half its last area (a blob that split) counts its travel from there.
  double min_travel = 1.0;
  int travel_frames = 20;
  // Only bird-like masks are held: at least min_area pixels (the evaluation's smallest bird)
  // and no more elongated than max_elongation (MaskElongation). The edge of a pole's shadow
  // creeping with the sun is a thin strip of foreground that stays put and whose centroid
  // wanders along it: without the shape rule it was most of what was held on a measured scene.
  int min_area = 20;
  double max_elongation = 5;
  // A held mask is dropped once the frame's mean absolute difference (grey levels, the three
  // channels averaged) to its reference pixels exceeds `change` on `change_frames`
  // consecutive frames: the bird left or moved. The reference is taken again every 40 frames
  // while the change is below half of `change`, so that slow light drift passes and a bird's
  // departure does not.
  double change = 10;
  int change_frames = 5;
  int max_held = 64;  // per view: the oldest is let go first beyond this

  // InputError naming the option (--hold-still-frames ...) when a value is out of range.
  void Check() const;
};

// One view's memory. Feed every detected frame in order.
class HeldMasks {
 public:
  explicit HeldMasks(const HeldMaskOptions& options);
  // Follows this frame's masks of source kMotion (the others are ignored), updates the held
  // masks against the BGR `image` and returns those still held, stamped with `frame`, source
  // kHeld, in the order they were taken.
  std::vector<InstanceMask> Update(const std::vector<InstanceMask>& motion, const cv::Mat& image,
                                   frame_t frame);
  long taken() const { return taken_; }      // masks held so far
  long dropped() const { return dropped_; }  // of which let go on change (or beyond max_held)

 private:
  struct Track {
    InstanceMask mask;
    std::deque<cv::Point2d> path;  // centroids of the last frames, the latest last
    double area = 0;
    int still = 0;      // consecutive frames it stayed put
    bool held = false;  // already taken (it stays followed, not taken twice)
  };
  struct Held {
    InstanceMask mask;
    cv::Mat reference;  // the frame's pixels over the mask's box, BGR
    cv::Rect box;
    int changed = 0;  // consecutive frames beyond options.change
    int age = 0;      // frames since the reference was taken
  };
  HeldMaskOptions options_;
  std::vector<Track> tracks_;
  std::vector<Held> held_;
  long taken_ = 0, dropped_ = 0;
};

// A view's live motion masks against its held ones: where a held mask and a motion mask
// overlap by at least `min_overlap` of the smaller one, the smaller is removed from its list (a
// landed bird's motion mask fading into the background is smaller than its held mask; a bird
// flying in front of a held one is usually larger). Masks of other sources are not compared.
void SettleHeldOverlaps(std::vector<InstanceMask>* motion, std::vector<InstanceMask>* held,
                        double min_overlap);

// After the fusion with a CNN's masks: appends to `masks` each held mask that overlaps none of
// them by `min_overlap` of the smaller, capped at max_pixels (CapMaskPixels). Where the CNN
// has the bird its mask stands: a held mask may be a fragment of the bird (a part that moved
// as it landed), and the network's mask of a sitting bird is what it was trained for.
void AddHeldMasks(std::vector<InstanceMask>* masks, std::vector<InstanceMask> held,
                  double min_overlap, int max_pixels);

}  // namespace aviary
