#include "aviary/detect/detect_recording.h"

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <memory>

#include <opencv2/core.hpp>
#include <tbb/parallel_for.h>

#include "aviary/detect/fusion.h"
#include "aviary/io/frame_reader.h"
#include "aviary/util/error.h"

namespace aviary {

namespace {

// The share of `mask`'s pixels (each kept pixel of a subsampled mask as its block) that are
// set in the CV_8UC1 `painted` (image size); 0 for an empty mask.
double CoveredShare(const InstanceMask& mask, const cv::Mat& painted) {
  AVIARY_CHECK(painted.type() == CV_8UC1);
  const cv::Rect box = mask.expanded_bbox() & cv::Rect(0, 0, painted.cols, painted.rows);
  if (box.empty()) return 0;
  cv::Mat own = cv::Mat::zeros(box.size(), CV_8UC1);
  PaintMask(mask, box.tl(), &own);
  const int area = cv::countNonZero(own);
  if (area == 0) return 0;
  cv::bitwise_and(own, painted(box), own);
  return static_cast<double>(cv::countNonZero(own)) / area;
}

// Motion masks are capped after fusion when a CNN is on, so that fusion compares full masks.
MotionDetectorOptions MotionOptionsFor(const DetectorOptions& options) {
  MotionDetectorOptions motion = options.motion;
  if (options.segmenter) motion.max_pixels = std::numeric_limits<int>::max();
  return motion;
}

}  // namespace

void DetectorOptions::Check() const {
  motion.Check();
  if (!use_motion && !segmenter) {
    ThrowInput("--no-motion needs --model: without either detector nothing would be found");
  }
  if (!(fusion_overlap > 0 && fusion_overlap <= 1)) {
    ThrowInput("--fusion-overlap must be in (0, 1] (got {})", fusion_overlap);
  }
  if (cnn_every < 1) ThrowInput("--cnn-every {}: expected >= 1", cnn_every);
  if (!(cnn_rerun_change >= 0 && cnn_rerun_change <= 255)) {
    ThrowInput("--cnn-rerun-change {}: grey levels in [0, 255] (0: off)", cnn_rerun_change);
  }
  if (!(cnn_drop_change >= 0 && cnn_drop_change <= 255)) {
    ThrowInput("--cnn-drop-change {}: grey levels in [0, 255] (0: off)", cnn_drop_change);
  }
  if (!(cnn_drop_max_motion >= 0 && cnn_drop_max_motion <= 1)) {
    ThrowInput("--cnn-drop-max-motion {}: a share in [0, 1] (1: off)", cnn_drop_max_motion);
  }
  if (cnn_change_frames < 1) {
    ThrowInput("--cnn-change-frames {}: expected >= 1 frame", cnn_change_frames);
  }
  hold.Check();
  if (hold.still_frames > 0 && !use_motion) {
    ThrowInput("--hold-still-frames {} needs background subtraction: it holds the masks of "
               "birds it saw land (drop --no-motion or set --hold-still-frames 0)",
               hold.still_frames);
  }
}

FrameDetector::FrameDetector(const DetectorOptions& options, int views)
    : options_(options),
      views_(views),
      motion_(MotionOptionsFor(options), options.use_motion ? views : 0),
      cnn_cache_(views),
      rerun_count_(views),
      drop_count_(views),
      cnn_frame_(views),
      cnn_runs_(views, 0),
      cnn_reruns_(views, 0),
      cnn_stale_(views, 0) {
  options.Check();
  // One segmenter per view: a view's frames go to one task at a time, and so to one segmenter
  // (they are not thread-safe). Made here, in view order, before the parallel loops.
  if (options.segmenter) {
    for (int v = 0; v < views; ++v) {
      segmenters_.push_back(options.segmenter());
      AVIARY_CHECK(segmenters_.back() != nullptr);
    }
  }
  if (options.hold.still_frames > 0) held_.assign(views, HeldMasks(options.hold));
}

long FrameDetector::cnn_runs() const {
  long total = 0;
  for (long n : cnn_runs_) total += n;
  return total;
}

long FrameDetector::cnn_reruns() const {
  long total = 0;
  for (long n : cnn_reruns_) total += n;
  return total;
}

long FrameDetector::cnn_stale() const {
  long total = 0;
  for (long n : cnn_stale_) total += n;
  return total;
}

long FrameDetector::held_taken() const {
  long total = 0;
  for (const HeldMasks& h : held_) total += h.taken();
  return total;
}

long FrameDetector::held_dropped() const {
  long total = 0;
  for (const HeldMasks& h : held_) total += h.dropped();
  return total;
}

std::string FrameDetector::segmenter() const {
  return segmenters_.empty() ? std::string() : segmenters_.front()->Describe();
}

void FrameDetector::Learn(const std::vector<cv::Mat>& images) {
  if (!options_.use_motion) return;
  AVIARY_CHECK(static_cast<int>(images.size()) == views_);
  tbb::parallel_for(0, views_, [&](int v) { motion_.Learn(v, images[v]); });
}

DetectionFrame FrameDetector::Detect(const std::vector<cv::Mat>& images, frame_t frame,
                                     long* duplicates, DetectionFrame* cnn_out) {
  AVIARY_CHECK(static_cast<int>(images.size()) == views_);
  DetectionFrame out;
  out.frame = frame;
  out.views.assign(views_, {});
  if (cnn_out != nullptr) {
    cnn_out->frame = frame;
    cnn_out->views.assign(views_, {});
  }
  std::vector<long> dropped(views_, 0);
  const bool run_cnn = detected_ % options_.cnn_every == 0;
  ++detected_;
  tbb::parallel_for(0, views_, [&](int v) {
    std::vector<InstanceMask> motion;
    if (options_.use_motion) motion = motion_.Detect(v, images[v], frame);
    // Held masks of landed birds: beside the live motion masks (the smaller of two overlapping
    // goes), and after the fusion below only where no CNN mask stands for the bird.
    std::vector<InstanceMask> held;
    if (!held_.empty()) {
      held = held_[v].Update(motion, images[v], frame);
      SettleHeldOverlaps(&motion, &held, options_.fusion_overlap);
    }
    if (segmenters_.empty()) {
      out.views[v] = std::move(motion);
      for (auto& h : held) out.views[v].push_back(std::move(h));
      return;
    }
    // Between runs, each reused mask counts the consecutive frames whose pixels differ from
    // the CNN's frame by more than each threshold; at cnn_change_frames the view's CNN runs
    // again (cnn_rerun_change) or the mask is dropped (cnn_drop_change).
    bool rerun = false;
    const bool watch = options_.cnn_rerun_change > 0 || options_.cnn_drop_change > 0;
    if (!run_cnn && watch && !cnn_frame_[v].empty()) {
      std::vector<double> change(cnn_cache_[v].size());
      for (std::size_t i = 0; i < change.size(); ++i) {
        change[i] = MeanChangeUnder(cnn_cache_[v][i], images[v], cnn_frame_[v]);
      }
      const auto count = [&](std::vector<int>& counts, double threshold) {
        for (std::size_t i = 0; i < change.size(); ++i) {
          counts[i] = threshold > 0 && change[i] > threshold ? counts[i] + 1 : 0;
        }
      };
      count(rerun_count_[v], options_.cnn_rerun_change);
      rerun = std::any_of(rerun_count_[v].begin(), rerun_count_[v].end(),
                          [&](int n) { return n >= options_.cnn_change_frames; });
      if (!rerun && options_.cnn_drop_change > 0) {
        count(drop_count_[v], options_.cnn_drop_change);
        // A changed mask that background subtraction covers beyond cnn_drop_max_motion is not
        // stale: its count starts again. The motion masks are painted once, if any changed.
        if (options_.cnn_drop_max_motion < 1) {
          cv::Mat painted;
          for (std::size_t i = 0; i < change.size(); ++i) {
            if (drop_count_[v][i] == 0) continue;
            if (painted.empty()) {
              painted = cv::Mat::zeros(images[v].size(), CV_8UC1);
              for (const InstanceMask& m : motion) PaintMask(m, cv::Point(0, 0), &painted);
            }
            if (CoveredShare(cnn_cache_[v][i], painted) > options_.cnn_drop_max_motion) {
              drop_count_[v][i] = 0;
            }
          }
        }
        std::size_t kept = 0;
        for (std::size_t i = 0; i < change.size(); ++i) {
          if (drop_count_[v][i] >= options_.cnn_change_frames) {
            ++cnn_stale_[v];
            continue;
          }
          if (kept != i) {  // (a self-move would empty the mask)
            cnn_cache_[v][kept] = std::move(cnn_cache_[v][i]);
            rerun_count_[v][kept] = rerun_count_[v][i];
            drop_count_[v][kept] = drop_count_[v][i];
          }
          ++kept;
        }
        cnn_cache_[v].resize(kept);
        rerun_count_[v].resize(kept);
        drop_count_[v].resize(kept);
      }
    }
    if (run_cnn || rerun) {
      cnn_cache_[v] = segmenters_[v]->Segment(images[v], camera_t(v), frame);
      rerun_count_[v].assign(cnn_cache_[v].size(), 0);
      drop_count_[v].assign(cnn_cache_[v].size(), 0);
      ++cnn_runs_[v];
      if (rerun) ++cnn_reruns_[v];
      if (watch) images[v].copyTo(cnn_frame_[v]);
    }
    std::vector<InstanceMask> cnn = cnn_cache_[v];
    for (auto& m : cnn) m.frame = frame;
    if (cnn_out != nullptr) cnn_out->views[v] = cnn;
    FusionResult fused = FuseMasks(std::move(cnn), std::move(motion), options_.motion.max_pixels,
                                   options_.fusion_overlap, options_.fusion_prefer);
    out.views[v] = std::move(fused.masks);
    AddHeldMasks(&out.views[v], std::move(held), options_.fusion_overlap,
                 options_.motion.max_pixels);
    dropped[v] = fused.duplicates;
  });
  if (duplicates != nullptr) {
    *duplicates = 0;
    for (long d : dropped) *duplicates += d;
  }
  return out;
}

long FramesToProcess(const Recording& recording, long total, long start, long frames) {
  if (start < 0 || start >= total) {
    ThrowInput("--start {} is outside the recording's frames 0..{} ({})", start, total - 1,
               recording.dir().string());
  }
  const long available = total - start;
  if (frames == 0 || frames > available) {
    ThrowInput("--frames {}: the recording has {} frames from --start {} ({})", frames,
               available, start, recording.dir().string());
  }
  return frames < 0 ? available : frames;
}

std::vector<DetectionCamera> DetectionCamerasOf(const Recording& recording,
                                                const std::vector<std::string>& names) {
  std::vector<DetectionCamera> cameras;
  for (const auto& name : names) {
    const RecordingCamera* camera = recording.Find(name);
    AVIARY_CHECK(camera != nullptr);
    cameras.push_back({name, camera->width, camera->height});
  }
  return cameras;
}

std::vector<DetectionCamera> DetectionCamerasOf(const Recording& recording) {
  std::vector<std::string> names;
  for (const auto& camera : recording.cameras()) names.push_back(camera.name);
  return DetectionCamerasOf(recording, names);
}

DetectRecordingResult DetectRecording(const Recording& recording, const std::filesystem::path& out,
                                      const DetectRecordingOptions& options,
                                      const std::function<void(long, long)>& progress) {
  options.Check();
  MultiViewReader reader(recording);
  const long count =
      FramesToProcess(recording, reader.frame_count(), options.start, options.frames);
  const int views = static_cast<int>(reader.camera_count());
  const std::vector<DetectionCamera> cameras = DetectionCamerasOf(recording, reader.camera_names());
  DetectionsWriter writer(out, cameras);
  std::unique_ptr<DetectionsWriter> cnn_writer;
  if (!options.cnn_out.empty() && options.segmenter) {
    cnn_writer = std::make_unique<DetectionsWriter>(options.cnn_out, cameras);
  }
  FrameDetector detector(options, views);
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
    detector.Learn(images);
    ++result.preroll;
  }

  DetectionFrame frame, cnn;
  for (long i = 0; i < count; ++i) {
    if (!reader.Read(images, &frame.frame)) {
      ThrowInput("{}: the videos end at frame {}, before the {} frames asked for",
                 recording.dir().string(), frame.frame.value(), count);
    }
    long duplicates = 0;
    const frame_t index = frame.frame;
    frame = detector.Detect(images, index, &duplicates, cnn_writer ? &cnn : nullptr);
    result.duplicates += duplicates;
    for (int v = 0; v < views; ++v) {
      result.masks += static_cast<long>(frame.views[v].size());
      for (const auto& mask : frame.views[v]) {
        result.capped_masks += mask.step > 1;
        result.cnn_masks += mask.source == InstanceMask::kCnn;
      }
    }
    writer.Write(frame);
    if (cnn_writer) cnn_writer->Write(cnn);
    ++result.frames;
    if (progress) progress(i + 1, count);
  }
  result.cnn_runs = detector.cnn_runs();
  result.cnn_reruns = detector.cnn_reruns();
  result.cnn_stale = detector.cnn_stale();
  result.held_taken = detector.held_taken();
  result.held_dropped = detector.held_dropped();
  if (cnn_writer) cnn_writer->Commit();
  writer.Commit();
  return result;
}

}  // namespace aviary
