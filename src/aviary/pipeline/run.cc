#include "aviary/pipeline/run.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/info.h>

#include "aviary/detect/detect_recording.h"
#include "aviary/detect/masks.h"
#include "aviary/io/frame_reader.h"
#include "aviary/reconstruct/candidates.h"
#include "aviary/track/tracks_io.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/csv.h"
#include "aviary/util/error.h"
#include "aviary/wild/mot_io.h"

namespace aviary {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// MOTChallenge-3D rows written as tracks finish (grouped by track, not sorted by frame:
// sorting would hold the whole recording's tracks; every MOT reader, ours included, sorts).
class Mot3dStream {
 public:
  explicit Mot3dStream(const std::filesystem::path& path) : file_(path) {}
  void Write(const Track& track) {
    for (const TrackPoint& p : track.points) {
      MotDetection d;
      d.frame = p.frame;
      d.id = track.id;
      d.conf = p.filled ? 0.5 : 1;
      d.position_in_world = p.position;
      file_.stream() << Mot3dRow(d);
    }
  }
  void Commit() { file_.Commit(); }

 private:
  AtomicFile file_;
};

// One frame-set on its way through the pipeline.
struct Item {
  frame_t frame;
  bool preroll = false;
  std::vector<cv::Mat> images;
  DetectionFrame detections;
};

// Reconstruction, tracking and the writers of their outputs: the part of the pipeline shared
// by a run from a recording and a run from precomputed detections.
class BackEnd {
 public:
  BackEnd(const Rig& rig, const std::vector<DetectionCamera>& cameras, const RunOptions& options,
          const std::filesystem::path& dir, frame_t first, frame_t last, RunSummary* summary)
      : reconstructor_(MakeReconstructor(options.method, rig, cameras, options.reconstruct)),
        candidates_(dir / "candidates.csv", first, last,
                    MakesWeakPoints(options.method, options.reconstruct)),
        tracks_(dir / "tracks.csv", options.tracker.fps),
        mot_(dir / "tracks_mot3d.txt"),
        tracker_(options.tracker),
        joiner_(options.rests, options.tracker.fps, TrackerOutputLag(options.tracker)),
        max_weak_share_(options.tracker.max_weak_share),
        summary_(summary) {}

  void Push(const DetectionFrame& detections) {
    for (const auto& masks : detections.views) {
      summary_->masks += static_cast<long>(masks.size());
      for (const auto& m : masks) summary_->cnn_masks += m.source == InstanceMask::kCnn;
    }
    const auto t0 = Clock::now();
    std::optional<CandidateFrame> c = reconstructor_->Push(detections);
    summary_->reconstruct_seconds += Seconds(t0, Clock::now());
    if (c) Write(*c);
    ++summary_->frames;
  }

  void Finish() {
    const auto t0 = Clock::now();
    std::vector<CandidateFrame> rest = reconstructor_->Flush();
    summary_->reconstruct_seconds += Seconds(t0, Clock::now());
    for (const auto& c : rest) Write(c);
    const auto t1 = Clock::now();
    WriteTracks(joiner_.FinishFrom(tracker_));
    summary_->joined_tracks = joiner_.joined();
    summary_->cnn_masks_on_occluders = reconstructor_->cnn_masks_on_occluders();
    summary_->track_seconds += Seconds(t1, Clock::now());
    candidates_.Commit();
    tracks_.Commit();
    mot_.Commit();
  }

 private:
  void Write(const CandidateFrame& c) {
    summary_->candidates += static_cast<long>(c.candidates.size());
    candidates_.Write(c);
    const auto t0 = Clock::now();
    tracker_.Push(c);
    WriteTracks(joiner_.PushFrom(c.frame.value(), tracker_));
    summary_->track_seconds += Seconds(t0, Clock::now());
  }
  void WriteTracks(const std::vector<Track>& tracks) {
    for (const Track& t : tracks) {
      if (IsWeakTrack(t, max_weak_share_)) {
        ++summary_->weak_tracks;
        continue;
      }
      tracks_.Write(t);
      mot_.Write(t);
      ++summary_->tracks;
      summary_->track_points += static_cast<long>(t.points.size());
    }
  }

  std::unique_ptr<Reconstructor> reconstructor_;
  CandidatesWriter candidates_;
  TracksWriter tracks_;
  Mot3dStream mot_;
  Tracker tracker_;
  RestJoiner joiner_;
  double max_weak_share_;  // the tracker's: tracks mostly of weak points are not written
  RunSummary* summary_;
};

}  // namespace

void RunOptions::Check() const {
  reconstruct.Check();
  tracker.Check();
  rests.Check();
  if (start < 0) ThrowInput("--start {}: expected a frame >= 0", start);
  if (frames == 0) ThrowInput("--frames 0: nothing to do (use -1 for the whole recording)");
  if (tokens < 0) ThrowInput("--tokens {}: expected >= 0", tokens);
}

RunSummary RunPipeline(const Recording& recording, const Rig& rig, const RunOptions& options_in,
                       const std::filesystem::path& out,
                       const std::function<void(const RunProgress&)>& progress) {
  RunOptions options = options_in;
  // Velocities are in m/s: the tracker works at the recording's rate when it is known.
  if (recording.fps() > 0) options.tracker.fps = recording.fps();
  options.Check();
  const auto t_begin = Clock::now();

  MultiViewReader reader(recording);
  const long count =
      FramesToProcess(recording, reader.frame_count(), options.start, options.frames);
  const int views = static_cast<int>(reader.camera_count());
  const std::vector<DetectionCamera> cameras = DetectionCamerasOf(recording, reader.camera_names());
  RunSummary summary;
  FrameDetector detector(options.detect, views);
  summary.segmenter = detector.segmenter();

  AtomicDirectory dir(out);
  // Checks every camera against the calibration (InputError naming a missing one) before
  // anything is decoded.
  const frame_t first(options.start), last(options.start + count - 1);
  BackEnd back_end(rig, cameras, options, dir.path(), first, last, &summary);
  DetectionsWriter detections_writer(dir.path() / "detections.rle", cameras);

  const long preroll_first =
      options.detect.use_motion ? std::max(0L, options.start - options.detect.motion.preroll)
                                : options.start;
  reader.Seek(frame_t(preroll_first));
  summary.preroll = options.start - preroll_first;

  const int threads = tbb::info::default_concurrency();
  const std::size_t tokens =
      options.tokens > 0 ? options.tokens : static_cast<std::size_t>(std::max(3, 2 * threads));
  long next_to_read = preroll_first;
  const long end = options.start + count;
  const auto t_start = std::make_shared<Clock::time_point>(Clock::now());

  tbb::parallel_pipeline(
      tokens,
      // Decoding: one thread, in frame order (the readers are sequential).
      tbb::make_filter<void, std::shared_ptr<Item>>(
          tbb::filter_mode::serial_in_order,
          [&](tbb::flow_control& fc) -> std::shared_ptr<Item> {
            if (next_to_read >= end) {
              fc.stop();
              return nullptr;
            }
            auto item = std::make_shared<Item>();
            const auto t0 = Clock::now();
            if (!reader.Read(item->images, &item->frame)) {
              ThrowInput("{}: the videos end at frame {}, before the {} frames asked for",
                         recording.dir().string(), next_to_read, count);
            }
            summary.decode_seconds += Seconds(t0, Clock::now());
            item->preroll = next_to_read < options.start;
            ++next_to_read;
            return item;
          }) &
          // Detection: in frame order (each view's background model learns frames in order),
          // views in parallel.
          tbb::make_filter<std::shared_ptr<Item>, std::shared_ptr<Item>>(
              tbb::filter_mode::serial_in_order,
              [&](std::shared_ptr<Item> item) {
                const auto t0 = Clock::now();
                if (item->preroll) {
                  detector.Learn(item->images);
                } else {
                  if (item->frame.value() == options.start) *t_start = Clock::now();
                  item->detections = detector.Detect(item->images, item->frame);
                }
                item->images.clear();  // the decoded frames are not needed further on
                summary.detect_seconds += Seconds(t0, Clock::now());
                return item;
              }) &
          // Reconstruction and tracking: in frame order, as the reconstructor and the tracker
          // are stateful; the writers follow.
          tbb::make_filter<std::shared_ptr<Item>, void>(
              tbb::filter_mode::serial_in_order, [&](std::shared_ptr<Item> item) {
                if (item->preroll) return;
                detections_writer.Write(item->detections);
                back_end.Push(item->detections);
                if (progress) {
                  progress({summary.frames, count, Seconds(*t_start, Clock::now())});
                }
              }));

  back_end.Finish();
  detections_writer.Commit();
  summary.cnn_runs = detector.cnn_runs();
  summary.cnn_stale = detector.cnn_stale();
  summary.wall_seconds = Seconds(t_begin, Clock::now());
  WriteFileAtomically(dir.path() / "summary.json", RunSummaryJson(summary));
  dir.Commit();
  return summary;
}

RunSummary RunFromDetections(const Rig& rig, const RunOptions& options_in, double fps,
                             const std::filesystem::path& out,
                             const std::function<void(const RunProgress&)>& progress) {
  RunOptions options = options_in;
  options.tracker.fps = fps;
  options.Check();
  const auto t_begin = Clock::now();
  DetectionsReader reader(options.detections);
  // The frame range: the file's frames from --start (its frame numbers are the recording's).
  DetectionFrame frame;
  bool have = reader.Read(&frame);
  while (have && frame.frame.value() < options.start) have = reader.Read(&frame);
  if (!have) {
    ThrowInput("{}: no frames from --start {}", options.detections.string(), options.start);
  }
  RunSummary summary;
  AtomicDirectory dir(out);
  const frame_t first = frame.frame;
  // Frames are counted in the file, which need not be contiguous only when written by hand;
  // the candidates' range is declared up front, so it is taken from --frames or the file.
  long count = options.frames;
  if (count < 0) {
    DetectionsReader counter(options.detections);
    DetectionFrame f;
    long n = 0;
    frame_t last_frame = first;
    while (counter.Read(&f)) {
      if (f.frame >= first) ++n, last_frame = f.frame;
    }
    count = last_frame.value() - first.value() + 1;
  }
  const frame_t last(first.value() + count - 1);
  BackEnd back_end(rig, reader.cameras(), options, dir.path(), first, last, &summary);
  const auto t_start = Clock::now();
  while (have && frame.frame <= last) {
    back_end.Push(frame);
    if (progress) progress({summary.frames, count, Seconds(t_start, Clock::now())});
    have = reader.Read(&frame);
  }
  back_end.Finish();
  summary.wall_seconds = Seconds(t_begin, Clock::now());
  WriteFileAtomically(dir.path() / "summary.json", RunSummaryJson(summary));
  dir.Commit();
  return summary;
}

std::string RunSummaryJson(const RunSummary& s) {
  nlohmann::ordered_json j;
  j["format_version"] = 1;
  j["frames"] = s.frames;
  j["preroll"] = s.preroll;
  j["masks"] = s.masks;
  j["cnn_masks"] = s.cnn_masks;
  j["cnn_runs"] = s.cnn_runs;
  j["cnn_stale"] = s.cnn_stale;
  j["candidates"] = s.candidates;
  j["cnn_masks_on_occluders"] = s.cnn_masks_on_occluders;
  j["tracks"] = s.tracks;
  j["track_points"] = s.track_points;
  j["weak_tracks"] = s.weak_tracks;
  j["joined_tracks"] = s.joined_tracks;
  j["segmenter"] = s.segmenter;
  j["seconds"] = {{"wall", s.wall_seconds},
                  {"decode", s.decode_seconds},
                  {"detect", s.detect_seconds},
                  {"reconstruct", s.reconstruct_seconds},
                  {"track", s.track_seconds}};
  const long sets = s.frames + s.preroll;
  j["frame_sets_per_second"] = s.wall_seconds > 0 ? sets / s.wall_seconds : 0.0;
  j["wall_over_decode"] = s.decode_seconds > 0 ? s.wall_seconds / s.decode_seconds : 0.0;
  return j.dump(2) + "\n";
}

}  // namespace aviary
