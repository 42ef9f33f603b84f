// The CNN half of the detector (DESIGN §4 detect): instance segmentation behind one interface,
// with backends chosen at run time by the model file. Background subtraction finds what moves;
// a segmenter finds birds that sit still. Backends: OpenCV DNN (ONNX, TensorFlow Mask R-CNN)
// here, and the project's own learned segmenter (libtorch) in its own library. Layouts, options
// and what is tested: docs/detect.md ("CNN instance segmentation").
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "aviary/detect/masks.h"
#include "aviary/util/ids.h"

namespace aviary {

// The score threshold of ONNX and TensorFlow models when --score-threshold is 0 (their files
// carry none): the usual detector default.
inline constexpr double kDnnScoreThreshold = 0.5;

struct SegmenterOptions {
  // Instances scored below are dropped. 0: the model's own: a learned model's (.pt) stored
  // min_score (`aviary detect train --score-threshold`; none when it has none),
  // kDnnScoreThreshold for ONNX and TensorFlow models; replayed masks (--cnn-in): none (the
  // recording run's threshold already applied).
  double score_threshold = 0;
  double mask_threshold = 0.5;   // a pixel belongs to an instance when its probability is above
  // Threads for inference. OpenCV DNN: cv::setNumThreads, which is process-wide (it also
  // bounds OpenCV's own loops, e.g. MOG2); views still run in parallel through TBB. 0: leave
  // the library's default.
  int threads = 1;
  // Size the frame is resized to before inference (both or neither); 0: the frame's own size.
  int input_width = 0;
  int input_height = 0;
  // TensorFlow Mask R-CNN: the graph text; empty: the model's path with extension .pbtxt.
  std::filesystem::path pbtxt;
  // TensorFlow Mask R-CNN: keep only this class (detection_out_final's class field); -1: all.
  int class_id = -1;
  // The learned segmenter (`.pt`): overrides of the thresholds and minimum area stored in the
  // model file (docs/detect.md "Learned segmenter"); 0: the model's own values.
  double segnet_threshold = 0;
  double segnet_core_threshold = 0;
  int segnet_min_area = 0;
  // The learned segmenter: the network also runs on the mirrored frame and the two maps are
  // averaged (test-time augmentation; twice the network's time).
  bool segnet_flip = false;
  // The learned segmenter: more model files, comma-separated, whose maps are averaged with the
  // model's (an ensemble, e.g. of training seeds; each adds the network's time once more).
  std::string segnet_ensemble;
  // Every backend: instances more elongated than this (MaskElongation: sqrt of the ratio of
  // their pixel covariance's eigenvalues) are dropped; 0: none. A bird, perched or flying, is
  // compact (measured under 3 for nearly all of them); perches, poles and their shadows, which
  // a CNN trained on few scenes takes for birds, are bars (docs/detect.md "Shape filter"). 4:
  // above nearly every bird, part of the best setting on the 5-minute scene (docs/pipeline.md).
  double max_elongation = 4;
  // Every backend, before the elongation filter: each instance is opened (erosion then
  // dilation) by a disc of radius `opening` x its largest inscribed radius, and each
  // connected piece left is an instance of its own (OpenMask); 0: off. A bird's body is its
  // thickest part; a mask that spilled onto the perch under it, a pole behind it or a
  // neighbour across a thin join loses those parts (docs/detect.md "Opening CNN masks").
  // 0.5: part of the best setting measured on the 5-minute scene (docs/pipeline.md).
  double opening = 0.5;

  // InputError naming the option ("--score-threshold ...") when a value is out of range.
  void Check() const;
};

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

// The pieces of `mask` opened by a disc (cv::MORPH_ELLIPSE, 2r + 1 pixels across) of radius
// r = round(fraction x the mask's largest inscribed radius: the maximum of its Euclidean
// distance transform), one instance per 8-connected piece, in OpenCV's label order, with the
// mask's camera, frame, source and score. Parts thinner than 2r (tails, legs, a perch the
// mask spilled onto) go; a join thinner than 2r splits the mask; a mask thinner than 2r
// everywhere (a one-pixel line at 0.5) vanishes. Returns the mask itself when fraction is 0,
// r rounds (half away from zero) to 0, or the mask is subsampled (step > 1) or empty.
std::vector<InstanceMask> OpenMask(const InstanceMask& mask, double fraction);

// `segmenter` with its instances opened by `opening` (OpenMask; 0: not) and then filtered by
// `max_elongation` (0: no filter); the segmenter itself when both are 0. Describe() says so.
std::unique_ptr<InstanceSegmenter> WithShapeFilter(std::unique_ptr<InstanceSegmenter> segmenter,
                                                   double max_elongation, double opening = 0);

// Makes one segmenter (one per view or per thread: backends are not thread-safe).
using SegmenterFactory = std::function<std::unique_ptr<InstanceSegmenter>()>;

// Picks the OpenCV DNN backend by the file's extension: `.onnx`: the Aviary ONNX layout;
// `.pb`: TensorFlow Object Detection API Mask R-CNN (with its `.pbtxt`). InputError naming
// the file and what is wrong for any other extension, a missing, unreadable or corrupt file,
// a missing .pbtxt, or a model whose outputs do not have the documented layout (an ONNX model
// is run once on a small blank frame to check that). Never a crash.
std::unique_ptr<InstanceSegmenter> LoadSegmenter(const std::filesystem::path& model,
                                                 const SegmenterOptions& options);

// The Aviary ONNX layout's outputs -> instances. `scores`: [1, K] (or [K]) probabilities;
// `masks`: [1, K, h, w] per-slot pixel probabilities at any h, w, resized (bilinear) to
// `frame_size`. One instance per slot scored >= score_threshold whose resized mask has a
// pixel > mask_threshold, in slot order. InputError prefixed by `model` when the tensors do
// not have this layout or a score is not in [0, 1].
std::vector<InstanceMask> DecodeAviaryOnnx(const cv::Mat& scores, const cv::Mat& masks,
                                           cv::Size frame_size, const SegmenterOptions& options,
                                           camera_t camera, frame_t frame,
                                           const std::string& model);

// OpenCV's TensorFlow Mask R-CNN outputs -> instances. `detections` (detection_out_final):
// [1, 1, N, 7], rows (image, class, score, left, top, right, bottom) with box corners as
// fractions of the frame; `masks` (detection_masks): [N', C, h, w] with N' >= N, the mask of
// detection i in masks[i, class_i], a box-relative probability map resized to the box. Rows
// scored below score_threshold, or of another class than class_id (when >= 0), are dropped,
// as are masks left empty. InputError prefixed by `model` for any other layout or a class
// outside 0..C-1.
std::vector<InstanceMask> DecodeMaskRcnn(const cv::Mat& detections, const cv::Mat& masks,
                                         cv::Size frame_size, const SegmenterOptions& options,
                                         camera_t camera, frame_t frame,
                                         const std::string& model);

}  // namespace aviary
