// `aviary detect train`: trains the learned segmenter (docs/detect.md "Learned segmenter") on a
// simulated dataset or on COCO instance annotations, and writes its model file (.pt).
#include <cmath>
#include <filesystem>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "aviary/cli/command.h"
#include "aviary/detect/learned/training.h"
#include "aviary/util/error.h"

namespace aviary::cli {
namespace {

namespace fs = std::filesystem;

class DetectTrain : public Command {
 public:
  void Register(OptionRegistry& r) override {
    TrainOptions& t = train_;
    r.Add("dataset", &dataset_,
          "simulated dataset to train on (aviary simulate --out, rendered); several as A,B: "
          "--frames from each");
    r.Add("coco", &coco_, "COCO instance annotations to train on instead (with --images)");
    r.Add("images", &images_, "directory of the images named by --coco");
    r.Required(r.Add("out", &out_, "model file to write (.pt, docs/formats.md)"));
    r.Add("frames", &sim_.frames, "frames sampled evenly over the dataset (every view of each)");
    r.Add("held_out", &sim_.held_out_fraction,
          "share of the sampled frames (the last ones) held out for the final check",
          "--held-out");
    r.Add("input_scale", &scale_, "the network sees frames resized by this factor (0.25..1)",
          "--input-scale");
    r.Add("core_erosion", &sim_.core_erosion,
          "core target: each bird's mask eroded by this many pixels at the input scale (1..8)",
          "--core-erosion");
    r.Add("head", &head_,
          "instance head: core (eroded masks seed instances) or centre (a centre heat map and "
          "offsets, docs/detect.md)");
    r.Add("centre_sigma", &centre_sigma_,
          "centre head: the heat map's Gaussian sigma, pixels at the input scale",
          "--centre-sigma");
    r.Add("peak_radius", &t.model.peak_radius,
          "centre head: a seed is a heat-map maximum within this radius, pixels at the input "
          "scale (stored in the model)",
          "--peak-radius");
    r.Add("offset_weight", &t.offset_weight, "centre head: weight of the offsets' L1 loss",
          "--offset-weight");
    r.Add("widths", &widths_, "channels per resolution level (2 to 5 levels)");
    r.Add("epochs", &t.epochs, "training epochs");
    r.Add("steps", &t.steps_per_epoch, "batches per epoch", "--steps");
    r.Add("batch", &t.batch, "crops per batch");
    r.Add("crop", &t.crop, "side of the square training crops, pixels at the input scale");
    r.Add("bird_crops", &t.bird_crop_fraction, "share of crops centred on a bird",
          "--bird-crops");
    r.Add("bird_crop_power", &t.bird_crop_power,
          "a bird crop's bird is drawn with probability proportional to its area^P, then a "
          "pixel of it (1: every bird pixel alike, 0: every bird alike)",
          "--bird-crop-power");
    r.Add("lr", &t.lr, "Adam learning rate (halved for the last third of the epochs)");
    r.Add("dice", &t.dice_weight,
          "weight of a soft Dice term added to each output's class-balanced loss (0: none)");
    r.Add("hard_negatives", &t.hard_negative_ratio,
          "online hard-negative mining: the negatives' loss also averages the R x positives "
          "hardest background pixels of each batch (0: off)",
          "--hard-negatives");
    r.Add("colour_jitter", &t.colour_jitter,
          "colour jitter J: each crop's channels scaled by gains in [1 - J, 1 + J] and shifted "
          "by up to J x 64 grey levels (0: off)",
          "--colour-jitter");
    r.Add("scale_jitter", &t.scale_jitter,
          "scale jitter J: each crop taken from a square of the crop's side times a factor in "
          "[1 / (1 + J), 1 + J] (log-uniform) and resized to the crop (0: off)",
          "--scale-jitter");
    r.Add("seed", &seed_, "random seed (weights, crops): same seed, same model on the CPU");
    r.Add("threads", &t.threads, "libtorch threads (0: every core)");
    r.Add("device", &t.device, "auto (CUDA when libtorch sees a GPU), cpu or cuda");
    r.Add("threshold", &t.model.threshold, "bird probability of a bird pixel (stored in the model)");
    r.Add("core_threshold", &t.model.core_threshold,
          "centre probability of an instance seed (stored in the model)", "--core-threshold");
    r.Add("min_area", &t.model.min_area, "smallest instance kept, full-resolution pixels",
          "--min-area");
    r.Add("score_threshold", &t.model.min_score,
          "instances scored (mean bird probability) below are dropped when the model runs, "
          "unless its run gives --score-threshold (stored in the model; 0: none)",
          "--score-threshold");
  }

  void Run(const OptionRegistry& r) override {
    if (dataset_.empty() == coco_.empty()) {
      ThrowInput("give either --dataset (a simulated dataset) or --coco with --images");
    }
    if (!coco_.empty() && images_.empty()) ThrowInput("--coco needs --images DIR");
    if (out_.extension() != ".pt") ThrowInput("--out {}: the model file's name must end in .pt", out_.string());
    if (seed_ < 0) ThrowInput("--seed {}: not negative", seed_);
    train_.seed = static_cast<unsigned>(seed_);
    train_.model.widths.clear();
    for (double w : widths_) {
      if (w != std::floor(w)) ThrowInput("--widths: {} is not a whole number", w);
      train_.model.widths.push_back(static_cast<int>(w));
    }
    train_.model.input_scale = scale_;
    const std::vector<fs::path> datasets = DatasetList(dataset_);
    if (head_ == "core") {
      train_.model.head = LearnedModelInfo::Head::kCore;
    } else if (head_ == "centre") {
      train_.model.head = LearnedModelInfo::Head::kCentre;
      if (!(centre_sigma_ >= 0.5 && centre_sigma_ <= 32)) {
        ThrowInput("--centre-sigma {}: outside 0.5..32 pixels", centre_sigma_);
      }
      sim_.centre_sigma = centre_sigma_;
    } else {
      ThrowInput("--head {}: core or centre", head_);
    }
    train_.model.trained_on =
        dataset_.empty() ? fmt::format("COCO {} ({} epochs x {} steps, seed {})", coco_.string(),
                                       train_.epochs, train_.steps_per_epoch, seed_)
                         : fmt::format("simulated {} ({} frames{}, {} epochs x {} steps, seed {})",
                                       dataset_, sim_.frames, datasets.size() > 1 ? " each" : "",
                                       train_.epochs, train_.steps_per_epoch, seed_);
    train_.Check();
    TrainingSets sets;
    if (!dataset_.empty()) {
      sim_.input_scale = scale_;
      sets = LoadSimulatedTrainingSets(datasets, sim_);
      train_.model.reference_width = sets.frame_width;
    } else {
      auto images =
          LoadCocoTrainingImages(coco_, images_, scale_, sim_.core_erosion, sim_.centre_sigma);
      // Hold out the last images (by id order) when there are enough.
      const std::size_t held = images.size() >= 4
          ? std::max<std::size_t>(1, std::lround(images.size() * sim_.held_out_fraction))
          : 0;
      sets.held_out.assign(images.end() - held, images.end());
      images.resize(images.size() - held);
      sets.train = std::move(images);
    }
    spdlog::info("detect train: {} training images, {} held out, {}x{} at input scale {}",
                 sets.train.size(), sets.held_out.size(), sets.train.at(0).bgr.cols,
                 sets.train.at(0).bgr.rows, scale_);
    const TrainReport report = TrainLearnedSegmenter(
        sets.train, sets.held_out, train_, out_, [](int epoch, int epochs, double loss) {
          spdlog::info("detect train: epoch {} of {}, loss {:.4f}", epoch, epochs, loss);
        });
    r.WriteEffective(EffectiveOptionsPathFor(out_, false));
    fmt::print("wrote {}: trained on {} ({} images) in {:.1f} s, loss {:.4f} -> {:.4f}\n",
               out_.string(), report.device, sets.train.size(), report.seconds,
               report.epoch_loss.front(), report.epoch_loss.back());
    if (!sets.held_out.empty()) {
      fmt::print("held-out pixels ({} images): precision {:.3f}, recall {:.3f}\n",
                 sets.held_out.size(), report.held_out.precision(), report.held_out.recall());
    }
  }

 private:
  // A comma-separated list of directories; one directory whose name has a comma is one.
  static std::vector<fs::path> DatasetList(const std::string& text) {
    if (text.empty()) return {};
    if (text.find(',') == std::string::npos || fs::is_directory(text)) return {fs::path(text)};
    std::vector<fs::path> list;
    for (const std::string& name : CommaList("--dataset", text)) list.emplace_back(name);
    return list;
  }

  std::string dataset_;
  fs::path coco_, images_, out_;
  SimulatedSetOptions sim_;
  TrainOptions train_;
  double scale_ = 0.5;
  std::string head_ = "core";
  double centre_sigma_ = 3;
  std::vector<double> widths_ = {12, 24, 48};
  int seed_ = 1;
};

}  // namespace

std::vector<CommandSpec> TrainCommands() {
  return {Spec<DetectTrain>("detect train",
                            "train the learned segmenter on a simulated dataset or COCO annotations")};
}

}  // namespace aviary::cli
