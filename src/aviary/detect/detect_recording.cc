#include "aviary/detect/detect_recording.h"

#include <algorithm>

#include <tbb/parallel_for.h>

#include "aviary/io/frame_reader.h"
#include "aviary/util/error.h"

namespace aviary {

DetectRecordingResult DetectRecording(const Recording& recording, const std::filesystem::path& out,
                                      const DetectRecordingOptions& options,
                                      const std::function<void(long, long)>& progress) {
  options.motion.Check();
  MultiViewReader reader(recording);
  const long total_frames = reader.frame_count();
  if (options.start < 0 || options.start >= total_frames) {
    ThrowInput("--start {} is outside the recording's frames 0..{} ({})", options.start,
               total_frames - 1, recording.dir().string());
  }
  const long available = total_frames - options.start;
  if (options.frames == 0 || options.frames > available) {
    ThrowInput("--frames {}: the recording has {} frames from --start {} ({})", options.frames,
               available, options.start, recording.dir().string());
  }
  const long count = options.frames < 0 ? available : options.frames;
  const int views = static_cast<int>(reader.camera_count());

  std::vector<DetectionCamera> cameras;
  for (const auto& name : reader.camera_names()) {
    const RecordingCamera* camera = recording.Find(name);
    AVIARY_CHECK(camera != nullptr);
    cameras.push_back({name, camera->width, camera->height});
  }
  DetectionsWriter writer(out, cameras);
  MotionDetector detector(options.motion, views);
  DetectRecordingResult result;

  std::vector<cv::Mat> images;
  // Pre-roll from the frames before `start` only: learning frames that are then detected
  // would teach the models the very birds they are asked to find (a bird that moves less
  // than its size per frame becomes background within a short warm-up).
  const long preroll_first = std::max(0L, options.start - options.motion.preroll);
  reader.Seek(frame_t(preroll_first));
  for (long f = preroll_first; f < options.start; ++f) {
    if (!reader.Read(images)) {
      ThrowInput("{}: the videos end at frame {} during the pre-roll", recording.dir().string(), f);
    }
    tbb::parallel_for(0, views, [&](int v) { detector.Learn(v, images[v]); });
    ++result.preroll;
  }

  DetectionFrame frame;
  for (long i = 0; i < count; ++i) {
    if (!reader.Read(images, &frame.frame)) {
      ThrowInput("{}: the videos end at frame {}, before the {} frames asked for",
                 recording.dir().string(), frame.frame.value(), count);
    }
    frame.views.assign(views, {});
    // Each view's model is touched by one task only; results land in their view's slot, so
    // the output does not depend on scheduling.
    tbb::parallel_for(0, views,
                      [&](int v) { frame.views[v] = detector.Detect(v, images[v], frame.frame); });
    for (const auto& masks : frame.views) {
      result.masks += static_cast<long>(masks.size());
      for (const auto& mask : masks) result.capped_masks += mask.step > 1;
    }
    writer.Write(frame);
    ++result.frames;
    if (progress) progress(i + 1, count);
  }
  writer.Commit();
  return result;
}

}  // namespace aviary
