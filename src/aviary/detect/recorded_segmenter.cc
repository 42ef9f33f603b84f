#include "aviary/detect/recorded_segmenter.h"

#include <memory>
#include <mutex>

#include <fmt/format.h>

#include "aviary/util/error.h"

namespace aviary {

namespace {

// The file and the frame read last, shared by the views' segmenters.
class RecordedMasks {
 public:
  RecordedMasks(const std::filesystem::path& path, const std::vector<DetectionCamera>& cameras,
                double min_score)
      : reader_(path), min_score_(min_score) {
    if (reader_.cameras() != cameras) {
      const auto list = [](const std::vector<DetectionCamera>& cams) {
        std::string text;
        for (const auto& c : cams) {
          text += fmt::format("{}{} {}x{}", text.empty() ? "" : " ", c.name, c.width, c.height);
        }
        return text.empty() ? std::string("none") : text;
      };
      ThrowInput("--cnn-in {}: its cameras ({}) are not the recording's ({})", path.string(),
                 list(reader_.cameras()), list(cameras));
    }
  }

  std::vector<InstanceMask> Masks(camera_t camera, frame_t frame) {
    std::lock_guard<std::mutex> lock(mutex_);
    while (!have_ || current_.frame < frame) {
      if (!reader_.Read(&current_)) {
        ThrowInput("--cnn-in {}: no frame {} ({})", reader_.path().string(), frame.value(),
                   have_ ? fmt::format("the file ends at frame {}", current_.frame.value())
                         : std::string("the file has no frames"));
      }
      have_ = true;
    }
    if (current_.frame != frame) {
      ThrowInput("--cnn-in {}: no frame {} (its next frame is {}: it was written for other "
                 "frames than --start and --frames ask for)",
                 reader_.path().string(), frame.value(), current_.frame.value());
    }
    std::vector<InstanceMask> masks;
    for (const InstanceMask& mask : current_.views.at(camera.value())) {
      if (mask.source != InstanceMask::kCnn || mask.score < min_score_) continue;
      masks.push_back(mask);
    }
    return masks;
  }

  std::string path() const { return reader_.path().string(); }

 private:
  std::mutex mutex_;
  DetectionsReader reader_;
  double min_score_;
  DetectionFrame current_;
  bool have_ = false;
};

class RecordedSegmenter : public InstanceSegmenter {
 public:
  explicit RecordedSegmenter(std::shared_ptr<RecordedMasks> masks) : masks_(std::move(masks)) {}
  std::string Describe() const override { return "recorded masks " + masks_->path(); }
  std::vector<InstanceMask> Segment(const cv::Mat&, camera_t camera, frame_t frame) override {
    return masks_->Masks(camera, frame);
  }

 private:
  std::shared_ptr<RecordedMasks> masks_;
};

}  // namespace

SegmenterFactory RecordedSegmenters(const std::filesystem::path& path,
                                    const std::vector<DetectionCamera>& cameras,
                                    double min_score) {
  auto masks = std::make_shared<RecordedMasks>(path, cameras, min_score);
  return [masks] { return std::make_unique<RecordedSegmenter>(masks); };
}

}  // namespace aviary
