#include "aviary/detect/detect_recording.h"

#include <algorithm>
#include <limits>

#include <tbb/parallel_for.h>

#include "aviary/detect/fusion.h"
#include "aviary/io/frame_reader.h"
#include "aviary/util/error.h"

namespace aviary {

DetectRecordingResult DetectRecording(const Recording& recording, const std::filesystem::path& out,
                                      const DetectRecordingOptions& options,
                                      const std::function<void(long, long)>& progress) {
  options.motion.Check();
  if (!options.use_motion && !options.segmenter) {
    ThrowInput("--no-motion needs --model: without either detector nothing would be found");
  }
  if (!(options.fusion_overlap > 0 && options.fusion_overlap <= 1)) {
    ThrowInput("--fusion-overlap must be in (0, 1] (got {})", options.fusion_overlap);
  }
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
  // Motion masks are capped after fusion, so that fusion compares full masks.
  MotionDetectorOptions uncapped = options.motion;
  uncapped.max_pixels = std::numeric_limits<int>::max();
  MotionDetector detector(options.segmenter ? uncapped : options.motion,
                          options.use_motion ? views : 0);
  // One segmenter per view: a view's frames go to one task at a time, and so to one segmenter
  // (they are not thread-safe). Made here, in view order, before the parallel loops.
  std::vector<std::unique_ptr<InstanceSegmenter>> segmenters;
  if (options.segmenter) {
    for (int v = 0; v < views; ++v) {
      segmenters.push_back(options.segmenter());
      AVIARY_CHECK(segmenters.back() != nullptr);
    }
  }
  DetectRecordingResult result;

  std::vector<cv::Mat> images;
  // Pre-roll from the frames before `start` only: learning frames that are then detected
  // would teach the models the very birds they are asked to find (a bird that moves less
  // than its size per frame becomes background within a short warm-up).
  const long preroll_first =
      options.use_motion ? std::max(0L, options.start - options.motion.preroll) : options.start;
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
    std::vector<long> duplicates(views, 0);
    tbb::parallel_for(0, views, [&](int v) {
      std::vector<InstanceMask> motion;
      if (options.use_motion) motion = detector.Detect(v, images[v], frame.frame);
      if (segmenters.empty()) {
        frame.views[v] = std::move(motion);
        return;
      }
      FusionResult fused =
          FuseMasks(segmenters[v]->Segment(images[v], camera_t(v), frame.frame),
                    std::move(motion), options.motion.max_pixels, options.fusion_overlap);
      frame.views[v] = std::move(fused.masks);
      duplicates[v] = fused.duplicates;
    });
    for (int v = 0; v < views; ++v) {
      result.duplicates += duplicates[v];
      result.masks += static_cast<long>(frame.views[v].size());
      for (const auto& mask : frame.views[v]) {
        result.capped_masks += mask.step > 1;
        result.cnn_masks += mask.source == InstanceMask::kCnn;
      }
    }
    writer.Write(frame);
    ++result.frames;
    if (progress) progress(i + 1, count);
  }
  writer.Commit();
  return result;
}

}  // namespace aviary
