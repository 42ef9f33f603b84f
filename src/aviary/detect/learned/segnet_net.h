// Internal to aviary_detect_learned: the network and the model file's writer, shared by the
// library's two libtorch translation units (learned_segmenter.cc, training.cc). Nothing
// outside this directory includes it: libtorch's headers are slow to compile.
#pragma once

#include <filesystem>
#include <memory>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <torch/torch.h>

#include "aviary/detect/learned/learned_segmenter.h"
#include "aviary/detect/learned/training.h"

namespace aviary::learned {

// U-Net-lite: per level two 3x3 convolutions (the first of each level below the top with
// stride 2), then per level back up a bilinear 2x upsampling, the skip connection of that
// level and one 3x3 convolution; a 1x1 head gives per pixel the bird logit, then (core head)
// the core logit ("core": the bird's pixels away from its outline, which separates birds that
// touch) or (centre head) the centre heat map's logit and the offset to the bird's centre, x
// and y in input pixels (LearnedModelInfo::Head).
// No normalisation layers: training and inference compute the same function, and batch
// statistics cannot make one image's output depend on another's.
class SegNetImpl : public torch::nn::Module {
 public:
  SegNetImpl(const std::vector<int>& widths, int outputs);
  // x: N x 3 x H x W (BGR / 255 - 0.5), H and W multiples of Multiple(); N x outputs x H x W.
  torch::Tensor forward(torch::Tensor x);
  int Multiple() const { return 1 << (static_cast<int>(down_.size()) - 1); }

 private:
  std::vector<torch::nn::Sequential> down_;
  std::vector<torch::nn::Sequential> up_;
  torch::nn::Conv2d head_{nullptr};
};
TORCH_MODULE(SegNet);

// The head's outputs per pixel for a model: 2 (core head) or 4 (centre head).
int Outputs(const LearnedModelInfo& info);

// BGR CV_8UC3 images (all of one size, a multiple of net->Multiple()) as a normalised float
// tensor N x 3 x H x W.
torch::Tensor ImagesToTensor(const std::vector<cv::Mat>& images);

// Bird and core (or centre heat-map) probabilities (CV_32F) of one image at the network's
// input scale, any size (padded by edge replication to a multiple and cropped back), and for a
// centre-head network the offsets in input pixels.
// flip: the mean of the outputs on the image and, mirrored back, on its mirror image (the
// offsets' x negated).
LearnedMaps RunNetwork(SegNet& net, const cv::Mat& bgr, torch::Device device,
                       bool flip = false);

// Writes the model file (header + weights, docs/formats.md) atomically.
void WriteLearnedModel(const std::filesystem::path& path, const LearnedModelInfo& info,
                       SegNet& net);

PixelCounts CountPixels(SegNet& net, const LearnedModelInfo& info,
                        const std::vector<TrainingImage>& images, torch::Device device);

}  // namespace aviary::learned
