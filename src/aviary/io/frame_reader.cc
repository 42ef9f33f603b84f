#include "aviary/io/frame_reader.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <opencv2/videoio.hpp>
#include <optional>

#include "aviary/util/error.h"

namespace aviary {
namespace {

// Codecs whose every frame is a key frame, so that CAP_PROP_POS_FRAMES lands exactly.
bool IsIntraOnly(int fourcc) {
  static const char* const kIntraOnly[] = {"FFV1", "MJPG", "HFYU", "FFVH", "PNG ", "png ",
                                           "UYVY", "YUY2", "I420", "IYUV", "BGR3", "BGRA",
                                           "RGB3", "Y800", "GREY", "RAW ", "huff", "ULRG"};
  return std::any_of(std::begin(kIntraOnly), std::end(kIntraOnly), [&](const char* code) {
    return fourcc == cv::VideoWriter::fourcc(code[0], code[1], code[2], code[3]);
  });
}

// Within this many frames ahead, decoding forward is cheaper than a seek whatever the codec.
constexpr long kGrabAheadFrames = 8;

void CheckCamerasAgree(const std::vector<const RecordingCamera*>& cameras, double fps,
                       long frames) {
  if (cameras.size() < 2) return;
  for (const auto* camera : cameras) {
    if (camera->timestamps.empty()) return;  // only checked when every camera has them
  }
  const RecordingCamera& reference = *cameras.front();
  double period = fps > 0 ? 1.0 / fps : 0.0;
  if (period == 0) {
    // Unknown rate: the reference camera's median step.
    std::vector<double> steps;
    for (std::size_t k = 1; k < reference.timestamps.size(); ++k) {
      steps.push_back(reference.timestamps[k] - reference.timestamps[k - 1]);
    }
    if (steps.empty()) return;  // one frame: nothing to be out of step with
    std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
    period = steps[steps.size() / 2];
  }
  for (std::size_t c = 1; c < cameras.size(); ++c) {
    const RecordingCamera& camera = *cameras[c];
    for (long k = 0; k < frames; ++k) {
      const double a = reference.timestamps[k], b = camera.timestamps[k];
      if (std::abs(a - b) > 0.5 * period) {
        ThrowInput(
            "{}: camera '{}' frame {} has time {} s but camera '{}' frame {} has {} s: more "
            "than half a frame period ({:.4g} s) apart, so the cameras are not synchronized by "
            "frame index (a dropped or duplicated frame?)",
            camera.timestamps_file->string(), camera.name, k, b, reference.name, k, a, period);
      }
    }
  }
}

}  // namespace

struct MultiViewReader::View {
  // A copy: the reader does not require the Recording to outlive it.
  std::optional<RecordingCamera> camera;
  cv::VideoCapture capture;
  bool intra_only = false;
  long position = 0;  // index of the frame the capture yields next

  void Open() {
    capture.release();
    if (!capture.open(camera->video.string(), cv::CAP_FFMPEG)) {
      ThrowInput("{}: cannot open the video of camera '{}'", camera->video.string(), camera->name);
    }
    position = 0;
  }

  void Grab(long count) {
    for (long i = 0; i < count; ++i) {
      if (!capture.grab()) {
        ThrowInput("{}: video of camera '{}' ends at frame {}, before its {} frames",
                   camera->video.string(), camera->name, position, camera->frame_count);
      }
      ++position;
    }
  }

  void Seek(long target) {
    if (target == position) return;
    if (target > position && target - position <= kGrabAheadFrames) return Grab(target - position);
    if (intra_only) {
      capture.set(cv::CAP_PROP_POS_FRAMES, static_cast<double>(target));
      if (std::llround(capture.get(cv::CAP_PROP_POS_FRAMES)) == target) {
        position = target;
        return;
      }
      Open();  // the container did not seek where asked: decode forward instead
    }
    if (target < position) Open();
    Grab(target - position);
  }
};

MultiViewReader::MultiViewReader(const Recording& recording, std::vector<std::string> cameras)
    : names_(std::move(cameras)) {
  if (names_.empty()) {
    for (const auto& camera : recording.cameras()) names_.push_back(camera.name);
  }
  std::vector<const RecordingCamera*> selected;
  for (const auto& name : names_) {
    const RecordingCamera* camera = recording.Find(name);
    if (!camera) ThrowInput("{}: the recording has no camera '{}'", recording.dir().string(), name);
    selected.push_back(camera);
  }
  AVIARY_CHECK(!selected.empty());
  frame_count_ = selected.front()->frame_count;
  for (const auto* camera : selected) frame_count_ = std::min(frame_count_, camera->frame_count);
  CheckCamerasAgree(selected, recording.fps(), frame_count_);
  for (const auto* camera : selected) {
    auto view = std::make_unique<View>();
    view->camera = *camera;
    view->camera->timestamps.clear();  // checked above; not needed for reading
    view->Open();
    view->intra_only = IsIntraOnly(static_cast<int>(view->capture.get(cv::CAP_PROP_FOURCC)));
    views_.push_back(std::move(view));
  }
}

MultiViewReader::~MultiViewReader() = default;
MultiViewReader::MultiViewReader(MultiViewReader&&) noexcept = default;
MultiViewReader& MultiViewReader::operator=(MultiViewReader&&) noexcept = default;

void MultiViewReader::Seek(frame_t frame) {
  if (frame.value() < 0 || frame.value() > frame_count_) {
    ThrowInput("cannot seek to frame {}: the recording has frames 0..{}", frame.value(),
               frame_count_ - 1);
  }
  // Seeking is per camera and independent: do it in parallel, like decoding.
  tbb::parallel_for(std::size_t{0}, views_.size(),
                    [&](std::size_t i) { views_[i]->Seek(frame.value()); });
  next_ = frame;
}

bool MultiViewReader::Read(std::vector<cv::Mat>& frames, frame_t* frame) {
  if (next_.value() >= frame_count_) return false;
  frames.resize(views_.size());
  tbb::parallel_for(std::size_t{0}, views_.size(), [&](std::size_t i) {
    View& view = *views_[i];
    AVIARY_CHECK(view.position == next_.value());
    if (!view.capture.read(frames[i])) {
      ThrowInput("{}: cannot decode frame {} of camera '{}' (its video should have {} frames)",
                 view.camera->video.string(), next_.value(), view.camera->name,
                 view.camera->frame_count);
    }
    ++view.position;
    const cv::Mat& image = frames[i];
    if (image.type() != CV_8UC3 || image.cols != view.camera->width ||
        image.rows != view.camera->height) {
      ThrowInput("{}: frame {} of camera '{}' is {}x{} with {} channels, expected {}x{} BGR",
                 view.camera->video.string(), next_.value(), view.camera->name, image.cols,
                 image.rows, image.channels(), view.camera->width, view.camera->height);
    }
  });
  if (frame) *frame = next_;
  ++next_;
  return true;
}

void CheckTimestampsAgree(const Recording& recording) {
  std::vector<const RecordingCamera*> cameras;
  for (const auto& camera : recording.cameras()) cameras.push_back(&camera);
  CheckCamerasAgree(cameras, recording.fps(), recording.common_frame_count());
}

}  // namespace aviary
