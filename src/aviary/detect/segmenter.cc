#include "aviary/detect/segmenter.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include "aviary/detect/motion_detector.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;

// OpenCV's exception text spans several lines ("OpenCV(4.6.0) file:line: error: (-2:...)
// message in function ..."): its message field alone, on one line.
std::string OneLine(const cv::Exception& e) {
  std::string text = e.err.empty() ? e.what() : e.err;
  std::replace(text.begin(), text.end(), '\n', ' ');
  return text;
}

std::string ShapeText(const cv::Mat& m) {
  std::string text = "[";
  for (int d = 0; d < m.dims; ++d) text += fmt::format("{}{}", d ? "," : "", m.size[d]);
  return text + "]";
}

void CheckReadableFile(const fs::path& path, const char* what) {
  std::error_code error;
  if (!fs::exists(path, error)) ThrowInput("{}: {} not found", path.string(), what);
  if (!fs::is_regular_file(path, error)) ThrowInput("{}: {} is not a file", path.string(), what);
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInput("{}: cannot read the {}", path.string(), what);
}

bool HasLayer(cv::dnn::Net& net, const std::string& name) { return net.getLayerId(name) >= 0; }

cv::Mat MakeBlob(const cv::Mat& bgr, const SegmenterOptions& options, double scale) {
  AVIARY_CHECK(bgr.type() == CV_8UC3);
  const cv::Size size = options.input_width > 0 ? cv::Size(options.input_width, options.input_height)
                                                 : bgr.size();
  // swapRB: both layouts take RGB; no crop: the whole frame, resized if asked.
  return cv::dnn::blobFromImage(bgr, scale, size, cv::Scalar(), /*swapRB=*/true, /*crop=*/false);
}

InstanceMask NewMask(camera_t camera, frame_t frame, float score) {
  InstanceMask mask;
  mask.camera = camera;
  mask.frame = frame;
  mask.source = InstanceMask::kCnn;
  mask.score = score;
  return mask;
}

// Both backends: a net, the output names it must have, and its decoding.
class DnnSegmenter : public InstanceSegmenter {
 public:
  DnnSegmenter(cv::dnn::Net net, std::string backend, fs::path model, SegmenterOptions options,
               std::vector<std::string> outputs)
      : net_(std::move(net)),
        backend_(std::move(backend)),
        model_(std::move(model)),
        options_(std::move(options)),
        outputs_(std::move(outputs)) {
    net_.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net_.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    for (const auto& name : outputs_) {
      if (!HasLayer(net_, name)) {
        std::string found;
        for (const auto& out : net_.getUnconnectedOutLayersNames()) {
          found += (found.empty() ? "" : ", ") + out;
        }
        ThrowInput("{}: the model has no output '{}' (its outputs: {}; layout: docs/detect.md)",
                   model_.string(), name, found);
      }
    }
  }

  std::string Describe() const override { return backend_ + " " + model_.string(); }

  std::vector<InstanceMask> Segment(const cv::Mat& bgr, camera_t camera, frame_t frame) override {
    AVIARY_CHECK(!bgr.empty() && bgr.type() == CV_8UC3);
    std::vector<cv::Mat> out;
    try {
      net_.setInput(MakeBlob(bgr, options_, InputScale()));
      net_.forward(out, outputs_);
    } catch (const cv::Exception& e) {
      ThrowInput("{}: inference failed on a {}x{} frame: {}", model_.string(), bgr.cols,
                 bgr.rows, OneLine(e));
    }
    AVIARY_CHECK(out.size() == 2);
    return Decode(out[0], out[1], bgr.size(), camera, frame);
  }

 protected:
  virtual double InputScale() const = 0;
  virtual std::vector<InstanceMask> Decode(const cv::Mat& first, const cv::Mat& second,
                                           cv::Size size, camera_t camera, frame_t frame) = 0;
  const SegmenterOptions& options() const { return options_; }
  const fs::path& model() const { return model_; }

 private:
  cv::dnn::Net net_;
  std::string backend_;
  fs::path model_;
  SegmenterOptions options_;
  std::vector<std::string> outputs_;
};

class OnnxSegmenter : public DnnSegmenter {
 public:
  OnnxSegmenter(cv::dnn::Net net, fs::path model, SegmenterOptions options)
      : DnnSegmenter(std::move(net), "onnx", std::move(model), std::move(options),
                     {"scores", "masks"}) {}

 protected:
  double InputScale() const override { return 1.0 / 255; }  // the layout: RGB in [0, 1]
  std::vector<InstanceMask> Decode(const cv::Mat& scores, const cv::Mat& masks, cv::Size size,
                                   camera_t camera, frame_t frame) override {
    return DecodeAviaryOnnx(scores, masks, size, options(), camera, frame, model().string());
  }
};

class MaskRcnnSegmenter : public DnnSegmenter {
 public:
  MaskRcnnSegmenter(cv::dnn::Net net, fs::path model, SegmenterOptions options)
      : DnnSegmenter(std::move(net), "tensorflow-mask-rcnn", std::move(model),
                     std::move(options), {"detection_out_final", "detection_masks"}) {}

 protected:
  double InputScale() const override { return 1.0; }  // as OpenCV's mask_rcnn sample: 0..255
  std::vector<InstanceMask> Decode(const cv::Mat& detections, const cv::Mat& masks,
                                   cv::Size size, camera_t camera, frame_t frame) override {
    return DecodeMaskRcnn(detections, masks, size, options(), camera, frame, model().string());
  }
};

// A probability map (CV_32F) -> the runs of its pixels above the threshold, at `offset`.
void AppendThresholded(const cv::Mat& probability, double threshold, cv::Point offset,
                       std::vector<MaskRun>* runs) {
  cv::Mat binary;
  cv::compare(probability, threshold, binary, cv::CMP_GT);
  AppendRuns(binary, offset, runs);
}

}  // namespace

void SegmenterOptions::Check() const {
  if (!(score_threshold >= 0 && score_threshold <= 1)) {
    ThrowInput("--score-threshold must be in [0, 1] (got {})", score_threshold);
  }
  if (!(mask_threshold >= 0 && mask_threshold < 1)) {
    ThrowInput("--mask-threshold must be in [0, 1) (got {})", mask_threshold);
  }
  if (threads < 0) ThrowInput("--cnn-threads must be >= 0 (got {})", threads);
  if (!(max_elongation == 0 || (max_elongation >= 1 && max_elongation <= 1e6))) {
    ThrowInput("--cnn-max-elongation must be 0 (no filter) or in [1, 1e6] (got {})",
               max_elongation);
  }
  if (!(opening >= 0 && opening <= 1)) {
    ThrowInput("--cnn-opening must be in [0, 1] (0: off; a share of each instance's inscribed "
               "radius; got {})",
               opening);
  }
  if (input_width < 0 || input_height < 0 || (input_width > 0) != (input_height > 0)) {
    ThrowInput("--cnn-width and --cnn-height must both be positive or both 0 (got {} and {})",
               input_width, input_height);
  }
  if (class_id < -1) ThrowInput("--cnn-class must be -1 (all) or a class id (got {})", class_id);
  if (!(segnet_threshold >= 0 && segnet_threshold < 1)) {
    ThrowInput("--segnet-threshold must be in [0, 1) (0: the model's; got {})", segnet_threshold);
  }
  if (!(segnet_core_threshold >= 0 && segnet_core_threshold < 1)) {
    ThrowInput("--segnet-core-threshold must be in [0, 1) (0: the model's; got {})",
               segnet_core_threshold);
  }
  if (segnet_min_area < 0) {
    ThrowInput("--segnet-min-area must be >= 0 (0: the model's; got {})", segnet_min_area);
  }
}

std::vector<InstanceMask> DecodeAviaryOnnx(const cv::Mat& scores, const cv::Mat& masks,
                                           cv::Size frame_size, const SegmenterOptions& options,
                                           camera_t camera, frame_t frame,
                                           const std::string& model) {
  const bool scores_ok = scores.type() == CV_32F && scores.isContinuous() &&
                         ((scores.dims == 2 && scores.size[0] == 1) || scores.dims == 1);
  if (!scores_ok || masks.type() != CV_32F || masks.dims != 4 || masks.size[0] != 1 ||
      !masks.isContinuous()) {
    ThrowInput("{}: outputs scores {} and masks {} do not have the layout scores [1,K], masks "
               "[1,K,h,w] of float (docs/detect.md)",
               model, ShapeText(scores), ShapeText(masks));
  }
  const int k_count = scores.dims == 2 ? scores.size[1] : scores.size[0];
  if (masks.size[1] != k_count) {
    ThrowInput("{}: scores {} has {} slots, masks {} has {}", model, ShapeText(scores), k_count,
               ShapeText(masks), masks.size[1]);
  }
  const int h = masks.size[2], w = masks.size[3];
  const float* score = scores.ptr<float>();
  std::vector<InstanceMask> out;
  for (int k = 0; k < k_count; ++k) {
    if (!(score[k] >= 0 && score[k] <= 1)) {
      ThrowInput("{}: score {} of slot {} is not a probability in [0, 1]", model, score[k], k);
    }
    if (score[k] < options.score_threshold) continue;
    // A view of slot k's h x w plane.
    const cv::Mat plane(h, w, CV_32F, const_cast<float*>(masks.ptr<float>(0, k)));
    cv::Mat resized;
    if (plane.size() == frame_size) {
      resized = plane;
    } else {
      cv::resize(plane, resized, frame_size, 0, 0, cv::INTER_LINEAR);
    }
    InstanceMask mask = NewMask(camera, frame, score[k]);
    AppendThresholded(resized, options.mask_threshold, {0, 0}, &mask.runs);
    if (!mask.runs.empty()) out.push_back(std::move(mask));
  }
  return out;
}

std::vector<InstanceMask> DecodeMaskRcnn(const cv::Mat& detections, const cv::Mat& masks,
                                         cv::Size frame_size, const SegmenterOptions& options,
                                         camera_t camera, frame_t frame,
                                         const std::string& model) {
  if (detections.type() != CV_32F || detections.dims != 4 || detections.size[0] != 1 ||
      detections.size[1] != 1 || detections.size[3] != 7 || !detections.isContinuous()) {
    ThrowInput("{}: detection_out_final is {}, expected [1,1,N,7] of float (docs/detect.md)",
               model, ShapeText(detections));
  }
  const int n = detections.size[2];
  if (masks.type() != CV_32F || masks.dims != 4 || masks.size[0] < n || !masks.isContinuous()) {
    ThrowInput("{}: detection_masks is {}, expected [N,C,h,w] of float with N >= {} "
               "(docs/detect.md)",
               model, ShapeText(masks), n);
  }
  const int classes = masks.size[1], h = masks.size[2], w = masks.size[3];
  const int width = frame_size.width, height = frame_size.height;
  std::vector<InstanceMask> out;
  for (int i = 0; i < n; ++i) {
    const float* row = detections.ptr<float>(0, 0, i);
    const float score = row[2];
    if (!(score >= 0 && score <= 1)) {
      ThrowInput("{}: detection {} has score {}, not a probability in [0, 1]", model, i, score);
    }
    if (score < options.score_threshold) continue;
    const float class_value = row[1];
    const int class_id = static_cast<int>(class_value);
    if (!(class_value >= 0) || class_id >= classes || class_id != class_value) {
      ThrowInput("{}: detection {} has class {}, detection_masks has classes 0..{}", model, i,
                 class_value, classes - 1);
    }
    if (options.class_id >= 0 && class_id != options.class_id) continue;
    // Box corners as fractions of the frame, clamped to it, as OpenCV's mask_rcnn sample does.
    auto to_pixel = [](float fraction, int size) {
      const double value = std::isfinite(fraction) ? double(fraction) * size : 0.0;
      return static_cast<int>(std::clamp(value, 0.0, double(size - 1)));
    };
    const int left = to_pixel(row[3], width), top = to_pixel(row[4], height);
    const int right = to_pixel(row[5], width), bottom = to_pixel(row[6], height);
    if (right < left || bottom < top) continue;  // a degenerate box: nothing to place
    const cv::Mat plane(h, w, CV_32F, const_cast<float*>(masks.ptr<float>(i, class_id)));
    cv::Mat resized;
    cv::resize(plane, resized, cv::Size(right - left + 1, bottom - top + 1), 0, 0,
               cv::INTER_LINEAR);
    InstanceMask mask = NewMask(camera, frame, score);
    AppendThresholded(resized, options.mask_threshold, {left, top}, &mask.runs);
    if (!mask.runs.empty()) out.push_back(std::move(mask));
  }
  return out;
}

namespace {

class ShapeFilteredSegmenter : public InstanceSegmenter {
 public:
  ShapeFilteredSegmenter(std::unique_ptr<InstanceSegmenter> inner, double max_elongation,
                         double opening)
      : inner_(std::move(inner)), max_elongation_(max_elongation), opening_(opening) {}
  std::string Describe() const override {
    std::string text = inner_->Describe();
    if (opening_ > 0) {
      text += fmt::format(", instances opened by {} of their inscribed radius", opening_);
    }
    if (max_elongation_ > 0) {
      text += fmt::format(", instances elongated over {} dropped", max_elongation_);
    }
    return text;
  }
  std::vector<InstanceMask> Segment(const cv::Mat& bgr, camera_t camera, frame_t frame) override {
    std::vector<InstanceMask> found = inner_->Segment(bgr, camera, frame);
    if (opening_ > 0) {
      std::vector<InstanceMask> pieces;
      for (const InstanceMask& mask : found) {
        for (InstanceMask& piece : OpenMask(mask, opening_)) pieces.push_back(std::move(piece));
      }
      found = std::move(pieces);
    }
    if (max_elongation_ > 0) {
      std::erase_if(found,
                    [&](const InstanceMask& m) { return MaskElongation(m) > max_elongation_; });
    }
    return found;
  }

 private:
  std::unique_ptr<InstanceSegmenter> inner_;
  double max_elongation_;
  double opening_;
};

}  // namespace

std::vector<InstanceMask> OpenMask(const InstanceMask& mask, double fraction) {
  if (fraction <= 0 || mask.step != 1 || mask.runs.empty()) return {mask};
  // The mask drawn in its bounding box with a one-pixel empty border, so that the distance
  // transform and the erosion see its outline everywhere.
  const cv::Rect box = mask.bbox();
  cv::Mat image = cv::Mat::zeros(box.height + 2, box.width + 2, CV_8UC1);
  PaintMask(mask, box.tl() - cv::Point(1, 1), &image);
  cv::Mat distance;
  cv::distanceTransform(image, distance, cv::DIST_L2, cv::DIST_MASK_5);
  double inscribed = 0;
  cv::minMaxLoc(distance, nullptr, &inscribed);
  const int radius = static_cast<int>(std::lround(fraction * inscribed));
  if (radius < 1) return {mask};
  cv::morphologyEx(image, image, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE,
                                             cv::Size(2 * radius + 1, 2 * radius + 1)));
  cv::Mat labels, stats, centroids;
  LabelComponents(image, &labels, &stats, &centroids);
  std::vector<InstanceMask> pieces = MasksFromLabels(labels, stats, 1, mask.camera, mask.frame);
  for (InstanceMask& piece : pieces) {
    piece.source = mask.source;
    piece.score = mask.score;
    for (MaskRun& run : piece.runs) {
      run.row += box.y - 1;
      run.col_begin += box.x - 1;
      run.col_end += box.x - 1;
    }
  }
  return pieces;
}

std::unique_ptr<InstanceSegmenter> WithShapeFilter(std::unique_ptr<InstanceSegmenter> segmenter,
                                                   double max_elongation, double opening) {
  if (max_elongation <= 0 && opening <= 0) return segmenter;
  return std::make_unique<ShapeFilteredSegmenter>(std::move(segmenter), max_elongation, opening);
}

std::unique_ptr<InstanceSegmenter> LoadSegmenter(const fs::path& model,
                                                 const SegmenterOptions& given) {
  given.Check();
  SegmenterOptions options = given;
  if (options.score_threshold == 0) options.score_threshold = kDnnScoreThreshold;
  const std::string ext = model.extension().string();
  if (ext != ".onnx" && ext != ".pb") {
    ThrowInput("{}: unknown model type '{}' (.onnx: Aviary ONNX layout; .pb with a .pbtxt: "
               "TensorFlow Mask R-CNN; docs/detect.md)",
               model.string(), ext);
  }
  CheckReadableFile(model, "model file");
  fs::path pbtxt;
  if (ext == ".pb") {
    pbtxt = options.pbtxt.empty() ? fs::path(model).replace_extension(".pbtxt") : options.pbtxt;
    std::error_code error;
    if (!fs::exists(pbtxt, error)) {
      ThrowInput("{}: a TensorFlow model needs its graph text {} (not found; give --pbtxt)",
                 model.string(), pbtxt.string());
    }
    CheckReadableFile(pbtxt, "graph text");
  }
  if (options.threads > 0) cv::setNumThreads(options.threads);
  cv::dnn::Net net;
  try {
    net = ext == ".onnx" ? cv::dnn::readNetFromONNX(model.string())
                         : cv::dnn::readNetFromTensorflow(model.string(), pbtxt.string());
  } catch (const cv::Exception& e) {
    ThrowInput("{}: not a model OpenCV {} can load: {}", model.string(), CV_VERSION, OneLine(e));
  }
  if (net.empty()) ThrowInput("{}: the model holds no layers", model.string());
  if (ext == ".pb") {
    return std::make_unique<MaskRcnnSegmenter>(std::move(net), model, options);
  }
  auto segmenter = std::make_unique<OnnxSegmenter>(std::move(net), model, options);
  // One run on a small blank frame: an output of the wrong shape fails here, at load, rather
  // than on the first frame of a long run. (Cheap for the models this layout is for.)
  const cv::Size probe = options.input_width > 0
                             ? cv::Size(options.input_width, options.input_height)
                             : cv::Size(64, 48);
  segmenter->Segment(cv::Mat(probe, CV_8UC3, cv::Scalar::all(128)), camera_t(0), frame_t(0));
  return segmenter;
}

}  // namespace aviary
