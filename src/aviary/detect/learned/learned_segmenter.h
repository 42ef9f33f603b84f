// The project's own learned segmenter (DESIGN §4 detect, the CNN half; docs/detect.md
// "Learned segmenter"): a small fully convolutional network, trained by `aviary detect train`
// on simulated frames and their instance maps (or COCO annotations), that finds birds in one
// frame, still or not. This header and training.h are the library's interface: they name no
// libtorch type, so only the library's own two translation units compile libtorch's headers.
//
// The model file (`.pt`, docs/formats.md "Learned segmenter model") is Aviary's own format, not
// a TorchScript or pickle file: a versioned text header (architecture, input scale,
// thresholds, payload size and FNV-1a hash) and the parameters as raw little-endian float32
// tensors. Every error in it (wrong magic or version, a header field missing or out of range,
// a truncated or altered payload, a tensor of the wrong name or shape) is an InputError naming
// the file; libtorch never parses bytes from the file.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "aviary/detect/segmenter.h"

namespace aviary {

// What a model file's header holds (everything but the weights).
struct LearnedModelInfo {
  // 2 adds min_score; 3 adds head and peak_radius. Older files (no min_score: 0; the core
  // head) are still read.
  static constexpr int kFormatVersion = 3;
  int version = kFormatVersion;
  // Encoder widths, one per resolution level (full, 1/2, 1/4, ...): 2 to 5 levels.
  std::vector<int> widths = {12, 24, 48};
  // The network sees the frame resized by this factor (0.25 .. 1): the speed / small-bird
  // trade-off; masks come back at full resolution.
  double input_scale = 1.0;
  // Frame width the network was trained at (0: none, e.g. COCO images of mixed sizes). A frame
  // of another width is first resized to this width, so that birds keep the size in pixels
  // the network learned: the total factor is input_scale * reference_width / frame width.
  int reference_width = 0;
  double threshold = 0.5;       // bird probability above which a pixel is a bird pixel
  // What the network's second output is and how instances are made from it:
  // kCore: "core" probability (each bird's mask eroded on its own); connected components of
  //   core > core_threshold seed instances, every bird pixel joins its nearest seed.
  // kCentre: a heat map of the birds' centres (a Gaussian around each visible mask's centroid)
  //   and two more outputs, each bird pixel's offset to its bird's centre (as in
  //   Panoptic-DeepLab): local maxima of the heat map above core_threshold are the seeds, and
  //   every bird pixel joins the seed nearest to the centre its offset points at. One peak per
  //   bird however its core is shaped (a head and a body seeded apart make two cores), and two
  //   peaks for two birds that overlap in the image (which share a core).
  enum class Head { kCore, kCentre };
  Head head = Head::kCore;
  double core_threshold = 0.5;  // core probability (kCore) or heat-map peak (kCentre) of a seed
  // kCentre: a seed is a heat-map maximum over a (2 r + 1)^2 window, r in input-scale pixels.
  int peak_radius = 3;
  int min_area = 6;             // smallest instance kept, full-resolution pixels
  // Instances scored (mean bird probability) below this are dropped unless the user gives
  // `--score-threshold` (`aviary detect train --score-threshold`); 0: none. The model's
  // recommended setting, so that `--model M.pt` needs no threshold flags.
  double min_score = 0;
  std::string trained_on;       // free text: dataset and training command summary (one line)
};

struct LearnedSegmenterOptions {
  int threads = 0;  // libtorch intra-op threads for inference; 0: leave libtorch's default
  // Instances whose score (mean bird probability) is below are dropped (`--score-threshold`);
  // every instance's pixels are above the model's threshold, so only values above it filter.
  // 0: the model's own (LearnedModelInfo::min_score).
  double min_score = 0;
  // Inference-time overrides of the model file's values (`--segnet-threshold`,
  // `--segnet-core-threshold`, `--segnet-min-area`); 0: the model's own. The class-balanced
  // training loss puts too many pixels above 0.5 (bloated masks), so a higher bird threshold
  // tightens the masks without retraining.
  double threshold = 0;
  double core_threshold = 0;
  int min_area = 0;
  // The maps are the mean of the network's on the frame and (mirrored back) on its mirror
  // image, the offsets' x negated: test-time augmentation at twice the network's time.
  bool flip = false;
  // More models (`aviary detect train` files with the model's head, reference width and input
  // scale) whose maps are averaged with the model's, pixel by pixel before the instances are
  // cut: an ensemble (docs/detect.md "An ensemble of training seeds"; each adds the network's
  // time once more). The model's own thresholds and peak radius apply.
  std::vector<std::filesystem::path> ensemble;
};

// Keeps the memory the network's activations are freed into for the next forward pass, for
// the rest of the process: glibc's malloc, by default, maps every block above its mmap
// threshold (at most 32 MB; one activation of the reference model at 960x600 is 18-55 MB)
// afresh from the kernel and unmaps it when freed, so each forward pass touched hundreds of
// MB of new pages, and the page faults were three quarters of the network's time (471 ->
// 108 ms a view-frame with the reference model, learned_segmenter_bench at 960x600;
// docs/detect.md "Cost of the network: the activations' memory kept"). Sets M_MMAP_MAX to 0
// (every block from the heap), M_TRIM_THRESHOLD high (the heap's top is not given back) and
// M_ARENA_MAX to 1 (threads started later use the main arena too: a thread arena unmaps
// each of its 64 MB heaps that empties), once; no effect off glibc. The computed values do
// not change, only where they live.
void KeepFreedMemory();  // LoadLearnedSegmenter and TrainLearnedSegmenter call it

// Reads a model file's header only (InputError as for loading).
LearnedModelInfo ReadLearnedModelInfo(const std::filesystem::path& model);

// Loads a model file written by `aviary detect train` (extension `.pt`). InputError naming the
// file for anything wrong with it.
std::unique_ptr<InstanceSegmenter> LoadLearnedSegmenter(const std::filesystem::path& model,
                                                        const LearnedSegmenterOptions& options = {});

// Per-pixel maps of one frame at full resolution (tests, inspection): CV_32F bird and centre
// probabilities. The segmenter must come from LoadLearnedSegmenter.
struct LearnedMaps {
  cv::Mat bird, core;  // core: the core probability or (centre head) the centre heat map
  // Centre head only: each pixel's offset to its bird's centre, full-resolution pixels, and
  // the seeds' maximum window radius at full resolution.
  cv::Mat offset_x, offset_y;
  int peak_radius = 0;
};
LearnedMaps LearnedSegmenterMaps(InstanceSegmenter& segmenter, const cv::Mat& bgr);

// Instances from the two probability maps (full resolution, CV_32F): connected components of
// the thresholded centre map seed instances; every bird pixel joins the nearest seed (birds
// that touch are split along the line between their centres); bird components with no seed
// are instances of their own. Score = mean bird probability over the instance. Exposed for
// tests.
std::vector<InstanceMask> InstancesFromMaps(const cv::Mat& bird, const cv::Mat& core,
                                            const LearnedModelInfo& info, camera_t camera,
                                            frame_t frame);

// The centre head's instances (LearnedModelInfo::Head::kCentre): seeds are the local maxima of
// `maps.core` (the heat map) over a (2 maps.peak_radius + 1)^2 window above
// info.core_threshold on bird pixels (a plateau of equal maxima is one seed, at its centroid);
// in each 8-connected component of bird pixels, a component with no seed is one instance, one
// with several splits its pixels by the seed nearest to pixel + offset (pixel alone when the
// offsets are empty). Score as above. Exposed for tests.
std::vector<InstanceMask> InstancesFromCentres(const LearnedMaps& maps,
                                               const LearnedModelInfo& info, camera_t camera,
                                               frame_t frame);

}  // namespace aviary
