// The training loop (libtorch translation unit 2 of 2).
#include "aviary/detect/learned/training.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <random>
#include <thread>

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>

#include "aviary/detect/learned/segnet_net.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

using learned::SegNet;

// Bird pixels of every image, for crops centred on birds.
std::vector<std::vector<cv::Point>> BirdPixels(const std::vector<TrainingImage>& images) {
  std::vector<std::vector<cv::Point>> out(images.size());
  for (std::size_t i = 0; i < images.size(); ++i) cv::findNonZero(images[i].bird, out[i]);
  return out;
}

// One of `pixels` (not empty), each alike.
cv::Point DrawAlike(const std::vector<cv::Point>& pixels, std::mt19937& rng) {
  return pixels[std::uniform_int_distribution<std::size_t>(0, pixels.size() - 1)(rng)];
}

}  // namespace

BirdCropSampler::BirdCropSampler(const cv::Mat& bird, double power) {
  AVIARY_CHECK(bird.type() == CV_8UC1);
  cv::Mat labels;
  const int n = cv::connectedComponents(bird, labels, 8, CV_32S);
  std::vector<std::vector<cv::Point>> by_label(std::max(0, n - 1));
  for (int r = 0; r < labels.rows; ++r) {
    const int* l = labels.ptr<int>(r);
    for (int c = 0; c < labels.cols; ++c) {
      if (l[c] > 0) by_label[l[c] - 1].push_back({c, r});
    }
  }
  std::vector<double> weights;
  for (auto& pixels : by_label) {
    weights.push_back(std::pow(static_cast<double>(pixels.size()), power));
    birds_.push_back(std::move(pixels));
  }
  if (!birds_.empty()) pick_ = std::discrete_distribution<int>(weights.begin(), weights.end());
}

cv::Point BirdCropSampler::Draw(std::mt19937& rng) {
  AVIARY_CHECK(!birds_.empty());
  return DrawAlike(birds_[pick_(rng)], rng);
}

namespace {

// Mean binary cross-entropy of the positives and of the negatives, averaged: each class
// weighs half whatever its share of the pixels (birds are ~1% of a frame).
//
// `hard_ratio` > 0 (online hard-negative mining, as in OHEM and SSD's 3:1 rule): the negatives'
// half is itself split between the mean over every negative and the mean over the
// hard_ratio x positives hardest ones (at least 1% of the pixels). Without it the negatives'
// mean is dominated by the many easy background pixels (sky, gravel), and the few
// background pixels that look like a bird (perches, which are brown bars under the birds)
// barely move it. Measured: on synthetic frames with bird-coloured bars it nearly doubles the
// held-out pixel precision; on the simulated aviary (model G, docs/detect.md "What F's false
// positives are") it did not beat the plain loss. Written here rather than taken from a
// library: libtorch has no OHEM loss.
torch::Tensor BalancedLoss(const torch::Tensor& logits, const torch::Tensor& target,
                           double hard_ratio) {
  const torch::Tensor loss = torch::binary_cross_entropy_with_logits(
      logits, target, {}, {}, at::Reduction::None);
  const torch::Tensor positives = target.sum();
  const torch::Tensor negatives = target.numel() - positives;
  const torch::Tensor pos = (loss * target).sum() / positives.clamp_min(1);
  const torch::Tensor negative_loss = loss * (1 - target);
  torch::Tensor neg = negative_loss.sum() / negatives.clamp_min(1);
  if (hard_ratio > 0) {
    const std::int64_t count = negatives.item<std::int64_t>();
    const std::int64_t k = std::min<std::int64_t>(
        count, std::max<std::int64_t>(
                   static_cast<std::int64_t>(std::llround(hard_ratio * positives.item<double>())),
                   std::max<std::int64_t>(1, target.numel() / 100)));
    if (k > 0) {
      // Positives have a zero in negative_loss, below every negative's (a BCE is > 0).
      const torch::Tensor hardest = std::get<0>(negative_loss.flatten().topk(k));
      neg = 0.5 * (neg + hardest.mean());
    }
  }
  return 0.5 * (pos + neg);
}

// Soft Dice loss over the whole batch: 1 - 2|P∩T| / (|P| + |T|) with P the probabilities.
// It scores the mask's overlap as a whole, so every pixel put above a bird's outline costs as
// much as one missed inside it: it counters the bloat the class-balanced BCE causes (that
// weighs each missed bird pixel like ~100 background pixels).
torch::Tensor DiceLoss(const torch::Tensor& logits, const torch::Tensor& target) {
  const torch::Tensor p = torch::sigmoid(logits);
  return 1 - (2 * (p * target).sum() + 1) / (p.sum() + target.sum() + 1);
}

// The centre heat map's loss: CenterNet's penalty-reduced focal loss (Zhou et al. 2019,
// "Objects as Points"), normalised by the number of centres. Each centre pixel (target 1) is a
// positive, down-weighted by (1 - p)^2 once found; every other pixel a negative, down-weighted
// by p^2 and by (1 - target)^4 near a centre, so that the pixels next to a bird's centre are
// barely punished for being high. Written here: libtorch has no such loss.
torch::Tensor CentreFocalLoss(const torch::Tensor& logits, const torch::Tensor& target) {
  const torch::Tensor p = torch::sigmoid(logits).clamp(1e-4, 1 - 1e-4);
  const torch::Tensor positive = (target >= 1).to(torch::kFloat);
  const torch::Tensor pos = -(torch::log(p) * (1 - p).pow(2) * positive).sum();
  const torch::Tensor neg =
      -(torch::log(1 - p) * p.pow(2) * (1 - target).pow(4) * (1 - positive)).sum();
  return (pos + neg) / positive.sum().clamp_min(1);
}

// Offsets: mean absolute error (pixels) over the bird pixels, as Panoptic-DeepLab's L1.
torch::Tensor OffsetLoss(const torch::Tensor& predicted, const torch::Tensor& target,
                         const torch::Tensor& bird) {
  const torch::Tensor weight = bird.unsqueeze(1);
  return ((predicted - target).abs() * weight).sum() / (2 * weight.sum()).clamp_min(1);
}

}  // namespace

void TrainOptions::Check() const {
  if (epochs < 1) ThrowInput("--epochs {}: at least 1", epochs);
  if (steps_per_epoch < 1) ThrowInput("--steps {}: at least 1", steps_per_epoch);
  if (batch < 1 || batch > 256) ThrowInput("--batch {}: 1..256", batch);
  const int multiple = 1 << (static_cast<int>(model.widths.size()) - 1);
  if (crop < 16 || crop % multiple != 0) {
    ThrowInput("--crop {}: at least 16 and a multiple of {} (2^(levels-1))", crop, multiple);
  }
  if (!(bird_crop_fraction >= 0 && bird_crop_fraction <= 1)) {
    ThrowInput("--bird-crops {}: a fraction in [0, 1]", bird_crop_fraction);
  }
  if (!(bird_crop_power >= -1 && bird_crop_power <= 2)) {
    ThrowInput("--bird-crop-power {}: in [-1, 2] (1: every bird pixel alike, 0: every bird alike)",
               bird_crop_power);
  }
  if (!(lr > 0 && lr < 1)) ThrowInput("--lr {}: in (0, 1)", lr);
  if (!(dice_weight >= 0 && dice_weight <= 100)) ThrowInput("--dice {}: in [0, 100]", dice_weight);
  if (!(hard_negative_ratio >= 0 && hard_negative_ratio <= 1000)) {
    ThrowInput("--hard-negatives {}: in [0, 1000] (0: off)", hard_negative_ratio);
  }
  if (!(offset_weight >= 0 && offset_weight <= 100)) {
    ThrowInput("--offset-weight {}: in [0, 100]", offset_weight);
  }
  if (!(colour_jitter >= 0 && colour_jitter <= 0.5)) {
    ThrowInput("--colour-jitter {}: in [0, 0.5] (0: off)", colour_jitter);
  }
  if (!(scale_jitter >= 0 && scale_jitter <= 1)) {
    ThrowInput("--scale-jitter {}: in [0, 1] (0: off)", scale_jitter);
  }
  if (model.peak_radius < 1 || model.peak_radius > 32) {
    ThrowInput("--peak-radius {}: 1..32 pixels", model.peak_radius);
  }
  if (threads < 0) ThrowInput("--threads {}: 0 (every core) or more", threads);
  if (device != "auto" && device != "cpu" && device != "cuda") {
    ThrowInput("--device {}: auto, cpu or cuda", device);
  }
  if (model.widths.size() < 2 || model.widths.size() > 5) {
    ThrowInput("--widths: 2 to 5 levels, {} given", model.widths.size());
  }
  for (int w : model.widths) {
    if (w < 1 || w > 512) ThrowInput("--widths: {} outside 1..512", w);
  }
  // The inference settings stored in the model: what its reader accepts.
  if (!(model.threshold > 0 && model.threshold < 1)) {
    ThrowInput("--threshold {}: in (0, 1)", model.threshold);
  }
  if (!(model.core_threshold > 0 && model.core_threshold < 1)) {
    ThrowInput("--core-threshold {}: in (0, 1)", model.core_threshold);
  }
  if (model.min_area < 1) ThrowInput("--min-area {}: at least 1", model.min_area);
  if (!(model.min_score >= 0 && model.min_score < 1)) {
    ThrowInput("--score-threshold {}: in [0, 1) (0: none)", model.min_score);
  }
}

TrainingCrop CutTrainingCrop(const TrainingImage& image, const cv::Rect& source, int crop,
                             bool flip, bool centre_head) {
  AVIARY_CHECK(source.width == source.height && crop > 0);
  TrainingCrop out;  // fresh buffers: the images are never written
  const cv::Mat& heat = centre_head ? image.centre : image.core;
  if (flip) {
    cv::flip(image.bgr(source), out.bgr, 1);
    cv::flip(image.bird(source), out.bird, 1);
    cv::flip(heat(source), out.heat, 1);
    if (centre_head) cv::flip(image.offset(source), out.offset, 1);
  } else {
    out.bgr = image.bgr(source).clone();
    out.bird = image.bird(source);
    out.heat = heat(source);
    if (centre_head) out.offset = image.offset(source);
  }
  if (source.width == crop) return out;
  const cv::Size size(crop, crop);
  cv::Mat frame, mask, map, shift;
  cv::resize(out.bgr, frame, size, 0, 0, source.width > crop ? cv::INTER_AREA : cv::INTER_LINEAR);
  cv::resize(out.bird, mask, size, 0, 0, cv::INTER_NEAREST);
  cv::resize(out.heat, map, size, 0, 0, centre_head ? cv::INTER_LINEAR : cv::INTER_NEAREST);
  out.bgr = frame;
  out.bird = mask;
  out.heat = map;
  if (centre_head) {
    cv::resize(out.offset, shift, size, 0, 0, cv::INTER_NEAREST);
    out.offset = shift * (static_cast<double>(crop) / source.width);
  }
  return out;
}

TrainReport TrainLearnedSegmenter(const std::vector<TrainingImage>& train,
                                  const std::vector<TrainingImage>& held_out,
                                  const TrainOptions& options, const std::filesystem::path& out,
                                  const std::function<void(int, int, double)>& progress) {
  options.Check();
  if (train.empty()) ThrowInput("no training images");
  const bool centre_head = options.model.head == LearnedModelInfo::Head::kCentre;
  if (centre_head) {
    for (const auto& image : train) {
      if (image.centre.empty() || image.offset.empty()) {
        ThrowInput(
            "training image {} has no centre targets: the centre head needs images "
            "loaded with a centre sigma",
            image.name);
      }
    }
  }
  for (const auto& image : train) {
    if (image.bgr.cols < options.crop || image.bgr.rows < options.crop) {
      ThrowInput("--crop {} is larger than training image {} ({}x{} at the input scale)",
                 options.crop, image.name, image.bgr.cols, image.bgr.rows);
    }
  }
  const auto start = std::chrono::steady_clock::now();
  TrainReport report;
  bool cuda = false;
  if (options.device == "cuda" || options.device == "auto") {
    cuda = torch::cuda::is_available();
    if (!cuda && options.device == "cuda") {
      ThrowInput("--device cuda: libtorch sees no CUDA device (Debian's libtorch is CPU-only); "
                 "use --device cpu or auto");
    }
  }
  const torch::Device device = cuda ? torch::Device(torch::kCUDA) : torch::Device(torch::kCPU);
  report.device = cuda ? "cuda" : "cpu";
  at::set_num_threads(options.threads > 0
                          ? options.threads
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency())));
  KeepFreedMemory();  // the activations' memory kept between batches (learned_segmenter.h)
  torch::manual_seed(options.seed);
  const int outputs = learned::Outputs(options.model);
  SegNet net(options.model.widths, outputs);
  net->to(device);
  net->train();
  torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(options.lr));

  std::mt19937 rng(options.seed);
  // Bird crops: a bird pixel drawn alike over the image's bird pixels (bird_crop_power 1, the
  // draws as before the option), or a bird drawn first (BirdCropSampler); only the one in use
  // is built (each holds every bird pixel of the training images).
  const bool by_bird = options.bird_crop_power != 1;
  const std::vector<std::vector<cv::Point>> bird_pixels =
      by_bird ? std::vector<std::vector<cv::Point>>() : BirdPixels(train);
  std::vector<BirdCropSampler> samplers;
  if (by_bird) {
    for (const TrainingImage& image : train) {
      samplers.emplace_back(image.bird, options.bird_crop_power);
    }
  }
  const auto has_birds = [&](int index) {
    return by_bird ? !samplers[index].empty() : !bird_pixels[index].empty();
  };
  const int crop = options.crop;
  std::vector<cv::Mat> images(options.batch);
  torch::Tensor target = torch::empty({options.batch, outputs, crop, crop}, torch::kFloat);
  const int decay_epoch = std::max(1, options.epochs * 2 / 3);
  for (int epoch = 0; epoch < options.epochs; ++epoch) {
    if (epoch == decay_epoch) {
      for (auto& group : optimizer.param_groups()) {
        static_cast<torch::optim::AdamOptions&>(group.options()).lr(options.lr / 2);
      }
    }
    double loss_sum = 0;
    for (int step = 0; step < options.steps_per_epoch; ++step) {
      float* t = target.data_ptr<float>();
      for (int b = 0; b < options.batch; ++b) {
        const int index = std::uniform_int_distribution<int>(0, static_cast<int>(train.size()) - 1)(rng);
        const TrainingImage& image = train[index];
        // The side of the square the crop is taken from: the crop's own, or with scale jitter
        // a log-uniform factor in [1 / (1 + J), 1 + J] of it (resized to the crop below;
        // within the image). No draw without jitter: the recipes before it train the same.
        int side = crop;
        if (options.scale_jitter > 0) {
          const double span = std::log1p(options.scale_jitter);
          const double factor =
              std::exp(std::uniform_real_distribution<double>(-span, span)(rng));
          side = std::clamp(static_cast<int>(std::lround(crop * factor)), 8,
                            std::min(image.bgr.cols, image.bgr.rows));
        }
        const int max_x = image.bgr.cols - side, max_y = image.bgr.rows - side;
        int x, y;
        const bool on_bird = std::uniform_real_distribution<double>(0, 1)(rng) <
                                 options.bird_crop_fraction &&
                             has_birds(index);
        if (on_bird) {
          const cv::Point p =
              by_bird ? samplers[index].Draw(rng) : DrawAlike(bird_pixels[index], rng);
          const int jitter = side / 4;
          x = p.x - side / 2 + std::uniform_int_distribution<int>(-jitter, jitter)(rng);
          y = p.y - side / 2 + std::uniform_int_distribution<int>(-jitter, jitter)(rng);
          x = std::clamp(x, 0, max_x);
          y = std::clamp(y, 0, max_y);
        } else {
          x = std::uniform_int_distribution<int>(0, max_x)(rng);
          y = std::uniform_int_distribution<int>(0, max_y)(rng);
        }
        const bool flip = std::uniform_int_distribution<int>(0, 1)(rng) == 1;
        const cv::Rect rect(x, y, side, side);
        TrainingCrop cut = CutTrainingCrop(image, rect, crop, flip, centre_head);
        images[b] = cut.bgr;
        const cv::Mat& bird = cut.bird;
        const cv::Mat& heat = cut.heat;
        const cv::Mat& offset = cut.offset;
        if (options.colour_jitter > 0) {  // in place: images[b] is this crop's own copy
          std::uniform_real_distribution<double> jitter(-options.colour_jitter,
                                                        options.colour_jitter);
          const double g0 = 1 + jitter(rng), g1 = 1 + jitter(rng), g2 = 1 + jitter(rng);
          const double shift = 64 * jitter(rng);
          cv::multiply(images[b], cv::Scalar(g0, g1, g2), images[b]);
          cv::add(images[b], cv::Scalar::all(shift), images[b]);  // saturating, both signs
        }
        // A mirrored image mirrors the offsets' x.
        const float x_sign = flip ? -1.0f : 1.0f;
        for (int r = 0; r < crop; ++r) {
          const uchar* br = bird.ptr<uchar>(r);
          float* tb = t + ((b * outputs + 0) * crop + r) * crop;
          float* th = t + ((b * outputs + 1) * crop + r) * crop;
          for (int c = 0; c < crop; ++c) tb[c] = br[c];
          if (centre_head) {
            const float* hr = heat.ptr<float>(r);
            const cv::Vec2f* orow = offset.ptr<cv::Vec2f>(r);
            float* tx = t + ((b * outputs + 2) * crop + r) * crop;
            float* ty = t + ((b * outputs + 3) * crop + r) * crop;
            for (int c = 0; c < crop; ++c) {
              th[c] = hr[c];
              tx[c] = x_sign * orow[c][0];
              ty[c] = orow[c][1];
            }
          } else {
            const uchar* cr = heat.ptr<uchar>(r);
            for (int c = 0; c < crop; ++c) th[c] = cr[c];
          }
        }
      }
      const torch::Tensor input = learned::ImagesToTensor(images).to(device);
      const torch::Tensor goal = target.to(device);
      optimizer.zero_grad();
      const torch::Tensor logits = net->forward(input);
      const double hard = options.hard_negative_ratio;
      torch::Tensor loss = BalancedLoss(logits.select(1, 0), goal.select(1, 0), hard);
      if (centre_head) {
        loss = loss + CentreFocalLoss(logits.select(1, 1), goal.select(1, 1)) +
               options.offset_weight *
                   OffsetLoss(logits.narrow(1, 2, 2), goal.narrow(1, 2, 2), goal.select(1, 0));
      } else {
        loss = loss + BalancedLoss(logits.select(1, 1), goal.select(1, 1), hard);
      }
      if (options.dice_weight > 0) {
        loss = loss + options.dice_weight * DiceLoss(logits.select(1, 0), goal.select(1, 0));
        if (!centre_head) {
          loss = loss + options.dice_weight * DiceLoss(logits.select(1, 1), goal.select(1, 1));
        }
      }
      loss.backward();
      optimizer.step();
      loss_sum += loss.item<double>();
    }
    report.epoch_loss.push_back(loss_sum / options.steps_per_epoch);
    if (progress) progress(epoch + 1, options.epochs, report.epoch_loss.back());
  }
  if (!held_out.empty()) {
    report.held_out = learned::CountPixels(net, options.model, held_out, device);
  }
  net->to(torch::kCPU);
  learned::WriteLearnedModel(out, options.model, net);
  report.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace aviary
