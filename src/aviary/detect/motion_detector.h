// Background subtraction (the paper's motion detector, after Zivkovic 2004): one OpenCV MOG2
// model per view, shadow suppression, a morphological clean-up, and one instance per
// connected component. It finds what moves (flying birds) and, by construction, loses birds
// that sit still long enough to become background; the CNN half of the detector
// (segmenter.h, fused in fusion.h) is what finds those. Every option's default and the
// reason for it: docs/detect.md.
#pragma once

#include <memory>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "aviary/detect/masks.h"

namespace aviary {

struct MotionDetectorOptions {
  int history = 500;            // frames the MOG2 model remembers
  double var_threshold = 64;    // squared Mahalanobis distance for "matches the background"
  // Hysteresis (0: off): the model's foreground at this lower threshold as well; a component
  // of its cleaned-up foreground is kept when it touches the strict foreground. A
  // low-contrast bird (the grey-brown females against the floor) that the strict threshold
  // sees only in specks is then found whole, while the weak threshold's noise specks, which
  // touch nothing, are not (docs/detect.md, "Hysteresis"). 9 (3 standard deviations): part of
  // the best setting measured on the 5-minute scene (docs/pipeline.md). Both labels come from
  // one model (DualThresholdMog2, dual_mog2.h: what two OpenCV MOG2s at the two thresholds
  // give, for about half their cost); without hysteresis OpenCV's MOG2 runs.
  double weak_var_threshold = 9;
  // With hysteresis: DualThresholdMog2's eight-pixel AVX2 update where the CPU has it (false:
  // its scalar update). The same labels bit for bit; there for the benchmark's baseline.
  bool vectorised_model = true;
  bool detect_shadows = true;   // shadow pixels (MOG2 value 127) are never foreground
  // Shadow pixels, cleaned up like the foreground, become masks of their own (source
  // kShadow) instead of being dropped: the foreground masks stay those of shadow detection
  // (blobs without their shadows), while the camouflaged birds MOG2 takes for shadows are not
  // lost. Meant for the 3D stage, where a shadow triangulates onto the floor or the wall it
  // lies on (ReconstructOptions::surface_margin) and a bird does not (docs/detect.md
  // "Shadow masks"). Without detect_shadows there are none (nothing is labelled shadow).
  bool shadow_masks = true;
  // A shadow component whose surroundings (the pixels within 2 of it) lie at least this
  // share on the foreground, all on one foreground component, is taken into it: a camouflaged
  // bird that MOG2 labels shadow in patches among its foreground (the brown females against
  // the tan walls) is one mask, while a cast shadow, which borders the bird that casts it
  // along a small part of its outline (about a quarter when it touches one side), and a patch
  // between two blobs stay shadow masks. 0 (off) by default: at 0.5 a 60 s scene's flying
  // recall goes 0.778 -> 0.786, but the 2-minute scene's WILD table loses 3 of 31 sequences
  // (probably through the fusion with the CNN's masks; docs/detect.md "Enclosed
  // shadow patches").
  double shadow_join_share = 0;
  // Ghosts (ghost_still_frames 0: off). A bird that sat long enough to be learnt leaves,
  // when it flies, the background it hid as foreground: the model holds the bird there, so
  // the empty seat is a mask (a "ghost") for about 50 frames (the bird's mode keeps the
  // background's weight share until (1 - 1/history)^n falls under 0.9), joined to the bird's
  // mask on its first frames of flight and then apart, in every view that saw it sit. With
  // N > 0, the foreground pixels that have kept their value (within 10 in every channel)
  // over the last N frames are grouped into components, and a component whose outline (its
  // pixels next to the background) has edges in the model's background and not in the
  // frame (the summed gradient magnitudes along it, the model's at least ghost_edge_ratio
  // times the frame's) is a ghost: the model restarts there from the frame
  // (DualThresholdMog2::Restart) and its pixels leave the foreground. A bird that has just
  // landed is still too, but its edges are in the frame, not in the model, and it stays.
  // Runs on DualThresholdMog2 (without hysteresis too: OpenCV's MOG2 cannot be restarted at
  // a pixel). 4 and 2: on s8's first minute the seats' 3D ghosts 334 -> 37 and flying
  // recall +0.009, with the pointcloud WILD tables of s8 and of the demo's scene kept; lower
  // ratios give better whole-scene tracks and lose WILD sequences (docs/detect.md "Ghosts
  // of take-offs").
  int ghost_still_frames = 4;
  double ghost_edge_ratio = 2;
  // The model learns the BGR frame (true) or its grey conversion (false). On one channel
  // MOG2's shadow test has no colour to check (its colour distortion is 0 by construction):
  // every pixel darker than the background by a ratio in [0.5, 1] is a "shadow", and dark
  // birds flying in front of lighter walls vanish with the shadows (docs/detect.md).
  bool colour = true;
  double learning_rate = -1;    // per-frame rate; negative: 1 / min(2 x frames seen, history)
  // Background subtraction on the frame shrunk this many times in each direction (cv::resize,
  // INTER_AREA), its masks scaled back up to the frame's pixels: downscale² times fewer pixels
  // to model and clean up. The kernel sides below apply at the reduced size, min_area in the
  // frame's pixels. 1 (off) by default: the masks' outlines coarsen (docs/detect.md "Cost").
  int downscale = 1;
  int open_size = 3;            // square kernel side (pixels) of the opening; 0 or 1: none
  int close_size = 5;           // square kernel side of the closing that follows; 0 or 1: none
  int min_area = 12;            // smallest component (pixels) kept as an instance
  int max_pixels = 2000;        // pixel cap per mask: larger masks are subsampled on a grid
  long preroll = 100;           // frames fed to the model before the first frame of interest

  // InputError naming the option ("--var-threshold ...") when a value is out of range.
  void Check() const;
};

// Subsamples `mask` on a regular grid (every step-th pixel of every step-th row, rows and
// columns counted from 0 in image coordinates) with the smallest step that leaves at most
// `max_pixels` pixels; sets mask->step. Masks within the cap are left untouched.
void CapMaskPixels(InstanceMask* mask, int max_pixels);

// cv::connectedComponentsWithStats (8-connected, CV_32S labels) with Grana's block-based
// algorithm (BBDT), which gives the same labels, stats and centroids as OpenCV's default
// (Spaghetti) but collects the stats three times faster (1.2 against 3.7 ms for a 960x600
// frame on one thread, OpenCV 4.6): the largest share of the clean-up after MOG2. Returns the
// label count (background included).
int LabelComponents(const cv::Mat& binary, cv::Mat* labels, cv::Mat* stats, cv::Mat* centroids);

// A dense mask found on an image shrunk `factor` times, in the pixels of the `image`-sized
// frame: each pixel becomes its factor x factor block (clipped to the image).
void UpscaleMask(InstanceMask* mask, int factor, cv::Size image);

// Run-length masks of the components of a CV_8UC1 image `labels` (CV_32S labels from
// connectedComponents), one per label in 1..count-1 with at least `min_area` pixels.
std::vector<InstanceMask> MasksFromLabels(const cv::Mat& labels, const cv::Mat& stats,
                                          int min_area, camera_t camera, frame_t frame);

// The masks MasksFromLabels(LabelComponents(binary)) gives, the same runs in the same order
// (each component's first 2x2 block in block-raster order, the order of Grana's BBDT labels),
// from the runs of the nonzero pixels of a CV_8UC1 image joined by union-find (8-connected):
// a cost in proportion to the rows and the runs, not to every pixel twice (a label image
// written and read back), which on the detector's sparse masks is several times less.
std::vector<InstanceMask> ComponentMasks(const cv::Mat& binary, int min_area, camera_t camera,
                                         frame_t frame);

class MotionDetector {
 public:
  // One background model per view. Views are independent: different views may be fed from
  // different threads at once; one view must be fed from one thread at a time, in frame order.
  MotionDetector(const MotionDetectorOptions& options, int views);
  ~MotionDetector();
  MotionDetector(MotionDetector&&) noexcept;
  MotionDetector& operator=(MotionDetector&&) noexcept;

  // Updates view `view`'s model with a BGR (or grey) frame without producing masks (pre-roll).
  void Learn(int view, const cv::Mat& image);
  // Updates the model and returns the instances of the frame's foreground, in OpenCV's
  // label order (deterministic for a given image), each capped at max_pixels.
  std::vector<InstanceMask> Detect(int view, const cv::Mat& image, frame_t frame);
  // The cleaned-up (and hysteresis) foreground (255) of the last Detect of `view` (tests,
  // inspection), at the reduced size with downscale > 1.
  const cv::Mat& foreground(int view) const;
  // The shadow masks' pixels (255) of the last Detect of `view` (shadow_masks and
  // detect_shadows only).
  const cv::Mat& shadows(int view) const;
  // Foreground pixels of `view` taken for ghosts (ghost_still_frames) so far, at the reduced
  // size with downscale > 1.
  long ghost_pixels(int view) const;

 private:
  struct View;
  // Feeds the model(s); with `masks`, also builds the cleaned-up (and hysteresis) foreground
  // and labels its components (labels, stats) for Detect.
  void Update(int view, const cv::Mat& image, bool masks);
  int ReducedMinArea() const;  // min_area at the reduced size (downscale)
  void AbsorbGhosts(View& view);  // ghost_still_frames: see the option
  void RememberInput(View& view);
  MotionDetectorOptions options_;
  std::vector<std::unique_ptr<View>> views_;
};

}  // namespace aviary
