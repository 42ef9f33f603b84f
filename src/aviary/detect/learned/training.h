// Training the learned segmenter (`aviary detect train`, docs/detect.md "Learned segmenter"):
// the training images with their per-pixel targets, read from a simulated dataset or from
// COCO instance annotations, and the training loop itself.
#pragma once

#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "aviary/detect/learned/learned_segmenter.h"

namespace aviary {

// One training image at the network's input scale, with its targets: `bird` (CV_8UC1, 1 on
// every bird pixel) and `core` (CV_8UC1, 1 on each bird's pixels at least `core_erosion` pixels,
// chessboard distance, inside its own outline: the default 1 keeps the pixels whose 8
// neighbours belong to the same bird; a bird too small for that keeps its deepest pixels), so
// that birds that touch have separate cores.
struct TrainingImage {
  cv::Mat bgr;   // CV_8UC3
  cv::Mat bird;  // CV_8UC1, 0/1
  cv::Mat core;  // CV_8UC1, 0/1
  // Centre-head targets (empty unless asked for): the centre heat map (CV_32F, a Gaussian of
  // the set sigma around each visible mask's centroid, the maximum where two overlap, exactly 1
  // at the pixel nearest each centroid) and each bird pixel's offset to its bird's centroid
  // (CV_32FC2, x and y in pixels; 0 off the birds).
  cv::Mat centre, offset;
  std::string name;  // "<camera>@<frame>" or the COCO file name, for messages
};

// Targets from an instance map (CV_8UC1 or CV_32S, 0 = background, k > 0 = instance k).
void TargetsFromInstances(const cv::Mat& ids, cv::Mat* bird, cv::Mat* core, int core_erosion = 1);
// The centre head's targets from an instance map (as above), sigma in pixels.
void CentreTargetsFromInstances(const cv::Mat& ids, double sigma, cv::Mat* centre, cv::Mat* offset);

// One training crop: the square `source` of `image` (any side inside it), mirrored
// left-right when `flip`, resized to crop x crop when its side differs (scale jitter): the
// frame by area when shrinking and bilinearly when enlarging, the bird and core masks and the
// offsets by nearest neighbour, the centre heat bilinearly, and the offsets scaled with the
// image (pixels of the crop; their x is not mirrored here: the training negates it with the
// flip). `bgr` is the crop's own copy; the others may share the image's memory.
struct TrainingCrop {
  cv::Mat bgr, bird, heat, offset;  // heat: `centre` for the centre head, else `core`
};
TrainingCrop CutTrainingCrop(const TrainingImage& image, const cv::Rect& source, int crop,
                             bool flip, bool centre_head);

// The centre of a bird crop (TrainOptions::bird_crop_power): the birds are the 8-connected
// components of a bird mask (CV_8UC1; birds that touch are one), one is drawn with
// probability proportional to its area^power, then one of its pixels alike.
class BirdCropSampler {
 public:
  BirdCropSampler(const cv::Mat& bird, double power);
  bool empty() const { return birds_.empty(); }
  int birds() const { return static_cast<int>(birds_.size()); }
  cv::Point Draw(std::mt19937& rng);  // not on an empty mask

 private:
  std::vector<std::vector<cv::Point>> birds_;
  std::discrete_distribution<int> pick_;
};

struct SimulatedSetOptions {
  int frames = 48;              // frames sampled evenly over the recording (every view each)
  double held_out_fraction = 0.15;  // the last share of the sampled frames is held out
  double input_scale = 1.0;     // images are resized by this factor (the model's input scale)
  int core_erosion = 1;         // core target: each bird eroded by this many pixels (input scale)
  double centre_sigma = 0;      // > 0: centre-head targets too, this sigma (input-scale pixels)
};

struct TrainingSets {
  std::vector<TrainingImage> train, held_out;
  int frame_width = 0;  // the videos' width (the model's reference_width)
};

// A dataset made by `aviary simulate` (recording/ videos, truth/instances/<camera>.inst).
// Frames are taken in time order; the held-out ones come after every training frame, so the
// check sees bird positions the training did not. InputError naming the file or directory when
// something is missing or inconsistent.
TrainingSets LoadSimulatedTrainingSets(const std::filesystem::path& dataset,
                                       const SimulatedSetOptions& options);
// Several datasets (`--dataset A,B`, for more textures and behaviours than one scene has):
// each sampled and split as above with the same options (`frames` from each), the sets
// concatenated in the given order. InputError when a dataset is given twice or the videos'
// widths differ (a model has one reference width).
TrainingSets LoadSimulatedTrainingSets(const std::vector<std::filesystem::path>& datasets,
                                       const SimulatedSetOptions& options);

// COCO instance annotations: "images" (id, file_name, width, height), "annotations" (image_id,
// segmentation as polygons or uncompressed RLE {"counts": [...], "size": [h, w]}, iscrowd).
// Images are read from `images_dir / file_name`. Every annotation is one bird (categories are
// not looked at). InputError naming the file (and the annotation id) for malformed JSON, a
// missing image, a size that disagrees, or a compressed (string) RLE.
std::vector<TrainingImage> LoadCocoTrainingImages(const std::filesystem::path& annotations,
                                                  const std::filesystem::path& images_dir,
                                                  double input_scale, int core_erosion = 1,
                                                  double centre_sigma = 0);
// The instance map (CV_32S) of one COCO image's annotations, for tests.
cv::Mat CocoInstanceMap(const std::filesystem::path& annotations, const std::string& file_name);

struct TrainOptions {
  LearnedModelInfo model;   // architecture, input scale and inference thresholds to store
  int epochs = 10;
  int steps_per_epoch = 100;  // batches per epoch
  int batch = 8;
  int crop = 96;              // square training crops, pixels at input scale
  double bird_crop_fraction = 0.5;  // share of crops centred on a bird pixel (the rest uniform)
  // Which bird a bird crop is centred on (`--bird-crop-power P`): a bird (an 8-connected
  // component of the bird mask) of an image is drawn with probability proportional to its
  // area^P, then a pixel of it at random. 1: every bird pixel alike (as before the option:
  // the large birds next to a camera then get most of the crops, the birds of 50-200 pixels a
  // few per cent); 0: every bird alike. Not the default: docs/detect.md "Crops by bird do
  // not help either".
  double bird_crop_power = 1;
  double lr = 2e-3;           // Adam learning rate (halved for the last third of the epochs)
  // Weight of a soft Dice term added to each channel's class-balanced BCE (0: none): tighter
  // masks (docs/detect.md "Learned segmenter").
  double dice_weight = 0;
  // Online hard-negative mining (`--hard-negatives`): > 0 adds, to each channel's negatives'
  // mean, the mean over the hard_negative_ratio x positives hardest negative pixels of the
  // batch (at least 1% of its pixels), so that bird-like background (perches) is learned as
  // background; 0: the plain class-balanced BCE. docs/detect.md "Hard negatives".
  double hard_negative_ratio = 0;
  // Centre head (model.head): weight of the offsets' L1 loss (pixels) against the bird map's
  // balanced BCE and the centre heat map's focal loss.
  double offset_weight = 0.05;
  // Colour jitter (`--colour-jitter J`, 0: off): each crop's three channels multiplied by their
  // own gain in [1 - J, 1 + J] and all shifted by up to J x 64 grey levels, so that the network
  // meets other light and colours than its training scene's.
  double colour_jitter = 0;
  // Scale jitter (`--scale-jitter J`, 0: off): each crop is taken from a square of the crop's
  // side times a log-uniform factor in [1 / (1 + J), 1 + J] and resized to the crop, so that
  // the network meets each bird at other sizes than the scene gives it (docs/detect.md
  // "Scale jitter does not help either": off by default).
  double scale_jitter = 0;
  unsigned seed = 1;
  int threads = 0;            // libtorch intra-op threads; 0: every core
  std::string device = "auto";  // auto, cpu or cuda

  void Check() const;  // InputError naming the option
};

struct PixelCounts {
  long long true_positive = 0, false_positive = 0, false_negative = 0;
  double precision() const;
  double recall() const;
};

struct TrainReport {
  std::vector<double> epoch_loss;  // mean training loss of each epoch
  PixelCounts held_out;            // pixel counts of the bird map on the held-out images
  std::string device;              // "cpu" or "cuda"
  double seconds = 0;
};

// Trains a network from scratch and writes the model file `out` atomically. `progress(epoch,
// epochs, loss)` is called after each epoch when given. Deterministic on the CPU for a given
// seed and thread count.
TrainReport TrainLearnedSegmenter(const std::vector<TrainingImage>& train,
                                  const std::vector<TrainingImage>& held_out,
                                  const TrainOptions& options, const std::filesystem::path& out,
                                  const std::function<void(int, int, double)>& progress = {});

// Pixel counts of a model's bird map (thresholded at its threshold) against images' targets.
PixelCounts EvaluatePixels(InstanceSegmenter& segmenter, const std::vector<TrainingImage>& images);

}  // namespace aviary
