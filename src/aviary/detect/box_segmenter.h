// Test support: a stand-in CNN for the tests of what runs a segmenter (detection, the
// pipeline), without a model file. Header only; nothing in the tools uses it.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "aviary/detect/segmenter.h"

namespace aviary {

// Finds one square CNN mask per box on every frame it is given, and counts its calls in
// `*calls` when given.
class BoxSegmenter : public InstanceSegmenter {
 public:
  explicit BoxSegmenter(std::vector<cv::Rect> boxes, int* calls = nullptr)
      : boxes_(std::move(boxes)), calls_(calls) {}
  std::string Describe() const override { return "boxes"; }
  std::vector<InstanceMask> Segment(const cv::Mat&, camera_t camera, frame_t frame) override {
    if (calls_ != nullptr) ++*calls_;
    std::vector<InstanceMask> out(boxes_.size());
    for (std::size_t i = 0; i < boxes_.size(); ++i) {
      out[i].camera = camera;
      out[i].frame = frame;
      out[i].source = InstanceMask::kCnn;
      const cv::Rect& b = boxes_[i];
      for (int r = b.y; r < b.y + b.height; ++r) out[i].runs.push_back({r, b.x, b.x + b.width});
    }
    return out;
  }

 private:
  std::vector<cv::Rect> boxes_;
  int* calls_;
};

}  // namespace aviary
