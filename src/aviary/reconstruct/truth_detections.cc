#include "aviary/reconstruct/truth_detections.h"

#include <algorithm>

#include "aviary/detect/motion_detector.h"
#include "aviary/util/error.h"

namespace aviary {

TruthDetections::TruthDetections(const std::filesystem::path& instances_dir,
                                 const std::vector<std::string>& cameras,
                                 const TruthDetectionOptions& options)
    : options_(options) {
  if (options.min_pixels < 1) ThrowInput("truth masks: min_pixels must be >= 1");
  if (options.max_pixels < 1) ThrowInput("truth masks: max_pixels must be >= 1");
  for (const std::string& name : cameras) {
    const auto file = InstanceFilePath(instances_dir, name);
    if (!std::filesystem::exists(file)) {
      ThrowInput("{}: camera {} has no truth instance file", file.string(), name);
    }
    readers_.emplace_back(file);
    cameras_.push_back({name, readers_.back().width(), readers_.back().height()});
    frames_ = readers_.size() == 1 ? readers_.back().frame_count()
                                   : std::min(frames_, readers_.back().frame_count());
  }
}

std::vector<InstanceMask> MasksFromInstanceMap(const cv::Mat& ids, camera_t camera, frame_t frame,
                                               const TruthDetectionOptions& options) {
  AVIARY_CHECK(ids.type() == CV_8UC1);
  std::vector<InstanceMask> by_bird(256);
  for (int r = 0; r < ids.rows; ++r) {
    const std::uint8_t* row = ids.ptr<std::uint8_t>(r);
    for (int c = 0; c < ids.cols;) {
      const std::uint8_t id = row[c];
      int e = c + 1;
      while (e < ids.cols && row[e] == id) ++e;
      if (id != 0) by_bird[id].runs.push_back({r, c, e});
      c = e;
    }
  }
  std::vector<InstanceMask> out;
  for (int id = 1; id < 256; ++id) {
    InstanceMask& m = by_bird[id];
    if (m.runs.empty() || m.area() < options.min_pixels) continue;
    m.camera = camera;
    m.frame = frame;
    CapMaskPixels(&m, options.max_pixels);
    out.push_back(std::move(m));
  }
  return out;
}

bool TruthDetections::Read(DetectionFrame* frame) {
  if (next_ >= frames_) return false;
  frame->frame = frame_t(next_);
  frame->views.assign(readers_.size(), {});
  cv::Mat ids;
  for (std::size_t v = 0; v < readers_.size(); ++v) {
    AVIARY_CHECK(readers_[v].Read(&ids));
    frame->views[v] = MasksFromInstanceMap(ids, camera_t(static_cast<int>(v)), frame->frame, options_);
  }
  ++next_;
  return true;
}

long WriteTruthDetections(const std::filesystem::path& instances_dir,
                          const std::vector<std::string>& cameras,
                          const TruthDetectionOptions& options, const std::filesystem::path& out) {
  TruthDetections truth(instances_dir, cameras, options);
  DetectionsWriter writer(out, truth.cameras());
  DetectionFrame frame;
  long frames = 0;
  while (truth.Read(&frame)) {
    writer.Write(frame);
    ++frames;
  }
  writer.Commit();
  return frames;
}

}  // namespace aviary
