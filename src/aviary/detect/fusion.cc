#include "aviary/detect/fusion.h"

#include <algorithm>

#include <opencv2/core.hpp>

#include "aviary/detect/motion_detector.h"
#include "aviary/util/error.h"

namespace aviary {

double OverlapOverSmaller(const InstanceMask& a, const InstanceMask& b) {
  const long smaller = std::min(a.expanded_area(), b.expanded_area());
  if (smaller == 0) return 0;
  const cv::Rect common = a.expanded_bbox() & b.expanded_bbox();
  if (common.empty()) return 0;
  // Rasterizing both over the boxes' intersection only: masks are at most a few thousand
  // pixels, and the intersection is no larger than the smaller mask's box.
  cv::Mat pa = cv::Mat::zeros(common.size(), CV_8UC1), pb = pa.clone();
  PaintMask(a, common.tl(), &pa);
  PaintMask(b, common.tl(), &pb);
  cv::Mat both;
  cv::bitwise_and(pa, pb, both);
  return std::min(1.0, double(cv::countNonZero(both)) / double(smaller));
}

const char* ToString(FusionPrefer prefer) {
  return prefer == FusionPrefer::kMotion ? "motion" : "cnn";
}

FusionPrefer ParseFusionPrefer(const std::string& name) {
  if (name == "motion") return FusionPrefer::kMotion;
  if (name == "cnn") return FusionPrefer::kCnn;
  ThrowInput("--fusion-prefer {}: expected motion or cnn", name);
}

FusionResult FuseMasks(std::vector<InstanceMask> cnn, std::vector<InstanceMask> motion,
                       int max_pixels, double min_overlap, FusionPrefer prefer) {
  AVIARY_CHECK(min_overlap > 0 && min_overlap <= 1 && max_pixels >= 1);
  FusionResult result;
  std::vector<InstanceMask>& kept = prefer == FusionPrefer::kCnn ? cnn : motion;
  std::vector<InstanceMask>& other = prefer == FusionPrefer::kCnn ? motion : cnn;
  result.masks = std::move(kept);
  const std::size_t cnn_count = result.masks.size();
  for (auto& mask : other) {
    bool duplicate = false;
    for (std::size_t c = 0; c < cnn_count && !duplicate; ++c) {
      duplicate = OverlapOverSmaller(mask, result.masks[c]) >= min_overlap;
    }
    if (duplicate) {
      ++result.duplicates;
    } else {
      result.masks.push_back(std::move(mask));
    }
  }
  for (auto& mask : result.masks) CapMaskPixels(&mask, max_pixels);
  return result;
}

}  // namespace aviary
