// The CNN half of the detector (DESIGN §4 detect): instance segmentation behind one interface,
// with backends chosen at run time by the model file. Background subtraction finds what moves;
// a segmenter finds birds that sit still. Backends: OpenCV DNN (ONNX, TensorFlow Mask R-CNN)
// here, and the project's own learned segmenter (libtorch) in its own library.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "aviary/detect/masks.h"
#include "aviary/util/ids.h"

namespace aviary {

class InstanceSegmenter {
 public:
  virtual ~InstanceSegmenter() = default;
  // Backend and model file, for the log and reports ("onnx model.onnx").
  virtual std::string Describe() const = 0;
  // The instances in one BGR frame of one view: source kCnn, score in [0, 1], full-resolution
  // run-length masks (the pixel cap is applied later, after fusion). Deterministic. One
  // segmenter is used by one thread at a time.
  virtual std::vector<InstanceMask> Segment(const cv::Mat& bgr, camera_t camera,
                                            frame_t frame) = 0;
};

// Makes one segmenter (one per view or per thread: backends are not thread-safe).
using SegmenterFactory = std::function<std::unique_ptr<InstanceSegmenter>()>;

}  // namespace aviary
