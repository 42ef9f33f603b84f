#include "aviary/detect/learned/learned_detect.h"

#include <opencv2/core.hpp>
#include <tbb/parallel_for.h>

#include "aviary/io/frame_reader.h"
#include "aviary/util/error.h"

namespace aviary {

std::vector<InstanceMask> FuseMasks(std::vector<InstanceMask> cnn,
                                    const std::vector<InstanceMask>& motion,
                                    double covered_fraction, cv::Size image_size) {
  // Label image of the CNN masks (1-based; a later mask overwrites an earlier one where
  // they overlap, which InstancesFromMaps never produces).
  cv::Mat owner = cv::Mat::zeros(image_size, CV_32S);
  for (std::size_t k = 0; k < cnn.size(); ++k) {
    for (const auto& run : cnn[k].runs) {
      owner.row(run.row).colRange(run.col_begin, run.col_end).setTo(static_cast<int>(k + 1));
    }
  }
  std::vector<bool> dropped(cnn.size(), false);
  std::vector<long> overlap(cnn.size() + 1);
  for (const auto& mask : motion) {
    std::fill(overlap.begin(), overlap.end(), 0);
    for (const auto& run : mask.runs) {
      const int* row = owner.ptr<int>(run.row);
      for (int c = run.col_begin; c < run.col_end; ++c) ++overlap[row[c]];
    }
    for (std::size_t k = 0; k < cnn.size(); ++k) {
      if (overlap[k + 1] >= covered_fraction * mask.area()) dropped[k] = true;
    }
  }
  std::vector<InstanceMask> out;
  for (std::size_t k = 0; k < cnn.size(); ++k) {
    if (!dropped[k]) out.push_back(std::move(cnn[k]));
  }
  out.insert(out.end(), motion.begin(), motion.end());
  return out;
}

DetectRecordingResult DetectRecordingLearned(const Recording& recording,
                                             const std::filesystem::path& out,
                                             const LearnedDetectOptions& options,
                                             InstanceSegmenter& segmenter,
                                             const std::function<void(long, long)>& progress) {
  const DetectRecordingOptions& o = options.recording;
  o.motion.Check();
  MultiViewReader reader(recording);
  const long total_frames = reader.frame_count();
  if (o.start < 0 || o.start >= total_frames) {
    ThrowInput("--start {} is outside the recording's frames 0..{} ({})", o.start,
               total_frames - 1, recording.dir().string());
  }
  const long available = total_frames - o.start;
  if (o.frames == 0 || o.frames > available) {
    ThrowInput("--frames {}: the recording has {} frames from --start {} ({})", o.frames,
               available, o.start, recording.dir().string());
  }
  const long count = o.frames < 0 ? available : o.frames;
  const int views = static_cast<int>(reader.camera_count());
  std::vector<DetectionCamera> cameras;
  for (const auto& name : reader.camera_names()) {
    const RecordingCamera* camera = recording.Find(name);
    AVIARY_CHECK(camera != nullptr);
    cameras.push_back({name, camera->width, camera->height});
  }
  DetectionsWriter writer(out, cameras);
  MotionDetector detector(o.motion, views);
  DetectRecordingResult result;
  std::vector<cv::Mat> images;
  if (options.fuse) {
    const long first = std::max(0L, o.start - o.motion.preroll);
    reader.Seek(frame_t(first));
    for (long f = first; f < o.start; ++f) {
      if (!reader.Read(images)) {
        ThrowInput("{}: the videos end at frame {} during the pre-roll", recording.dir().string(), f);
      }
      tbb::parallel_for(0, views, [&](int v) { detector.Learn(v, images[v]); });
      ++result.preroll;
    }
  } else {
    reader.Seek(frame_t(o.start));
  }
  DetectionFrame frame;
  std::vector<std::vector<InstanceMask>> motion(views);
  for (long i = 0; i < count; ++i) {
    if (!reader.Read(images, &frame.frame)) {
      ThrowInput("{}: the videos end at frame {}, before the {} frames asked for",
                 recording.dir().string(), frame.frame.value(), count);
    }
    frame.views.assign(views, {});
    if (options.fuse) {
      tbb::parallel_for(0, views,
                        [&](int v) { motion[v] = detector.Detect(v, images[v], frame.frame); });
    }
    // The segmenter runs the views one after another: libtorch parallelises inside each.
    for (int v = 0; v < views; ++v) {
      std::vector<InstanceMask> cnn = segmenter.Segment(images[v], camera_t(v), frame.frame);
      frame.views[v] = options.fuse ? FuseMasks(std::move(cnn), motion[v], options.covered_fraction,
                                                images[v].size())
                                    : std::move(cnn);
      for (auto& mask : frame.views[v]) CapMaskPixels(&mask, o.motion.max_pixels);
    }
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
