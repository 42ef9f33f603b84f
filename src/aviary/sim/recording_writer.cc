#include "aviary/sim/recording_writer.h"

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <optional>

#include <fmt/format.h>
#include <opencv2/videoio.hpp>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include "aviary/sim/h264_writer.h"
#include "aviary/sim/matroska_uids.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;

const char* Extension(VideoCodec codec) {
  switch (codec) {
    case VideoCodec::kFfv1:
      return ".mkv";
    case VideoCodec::kH264:
      return ".mp4";
  }
  throw InternalError("unknown codec");
}

// One video file: FFV1 through OpenCV's writer (lossless: the same bytes every time, measured),
// H.264 through H264Writer (h264_writer.h says why not OpenCV's; it throws InputError itself).
class VideoSink {
 public:
  VideoSink(VideoCodec codec, const fs::path& path, cv::Size size, double fps) {
    if (codec == VideoCodec::kH264) {
      h264_.emplace(path, size.width, size.height, fps);
    } else {
      ffv1_.emplace(path.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('F', 'F', 'V', '1'),
                    fps, size, true);
    }
  }
  bool opened() const { return h264_.has_value() || ffv1_->isOpened(); }
  void Write(const cv::Mat& image) {
    if (h264_) {
      h264_->Write(image);
    } else {
      ffv1_->write(image);
    }
  }
  void Close() {
    if (h264_) {
      h264_->Close();
    } else {
      ffv1_->release();
    }
  }

 private:
  std::optional<cv::VideoWriter> ffv1_;
  std::optional<H264Writer> h264_;
};

// A directory removed (with everything in it) unless released.
class StagingDir {
 public:
  explicit StagingDir(const fs::path& parent) {
    static std::atomic<int> counter{0};
    path_ = parent / fmt::format(".render-staging-{}-{}", ::getpid(), counter++);
    std::error_code error;
    fs::remove_all(path_, error);
    if (!fs::create_directory(path_, error) || error) {
      ThrowInput("cannot write into {}: {}", parent.string(),
                 error ? error.message() : "cannot create a staging directory");
    }
  }
  ~StagingDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  StagingDir(const StagingDir&) = delete;
  StagingDir& operator=(const StagingDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void MakeDirectory(const fs::path& dir) {
  std::error_code error;
  fs::create_directories(dir, error);
  if (error || !fs::is_directory(dir)) {
    ThrowInput("cannot create directory {}: {}", dir.string(),
               error ? error.message() : "a file of that name exists");
  }
}

// Replaces `target` by `staged`, moving any old `target` into `trash` (removed later).
void MoveIntoPlace(const fs::path& staged, const fs::path& target, const fs::path& trash) {
  std::error_code error;
  if (fs::exists(target)) {
    fs::rename(target, trash, error);
    if (error) ThrowInput("cannot replace {}: {}", target.string(), error.message());
  }
  fs::rename(staged, target, error);
  if (error) ThrowInput("cannot move the output into {}: {}", target.string(), error.message());
}

// Logs progress in steps of 10% of all view-frames, from whichever thread crosses a step.
class Progress {
 public:
  explicit Progress(long total) : total_(total) {}
  void Add() {
    const long done = ++done_;
    const int step = static_cast<int>(done * 10 / total_);
    int logged = logged_.load();
    while (step > logged) {
      if (logged_.compare_exchange_weak(logged, step)) {
        spdlog::info("render: {}% ({} of {} view-frames)", step * 10, done, total_);
        break;
      }
    }
  }

 private:
  long total_;
  std::atomic<long> done_{0};
  std::atomic<int> logged_{0};
};

struct RenderedFrame {
  long index = 0;
  cv::Mat image, ids;
};

std::string ManifestText(const Rig& rig, const RecordingWriteOptions& write) {
  std::string text = fmt::format(
      "# Simulated recording written by aviary (sim); see docs/formats.md.\n"
      "format_version = 1\nfps = {}\n",
      write.fps);
  if (!write.calibration.empty()) text += fmt::format("calibration = \"{}\"\n", write.calibration);
  for (const Camera& camera : rig.cameras()) {
    text += fmt::format(
        "\n[[camera]]\nname = \"{0}\"\nvideo = \"{0}{1}\"\ntimestamps = \"{0}_ts.txt\"\n",
        camera.name(), Extension(write.codec));
  }
  return text;
}

}  // namespace

const char* ToString(VideoCodec codec) { return codec == VideoCodec::kFfv1 ? "ffv1" : "h264"; }

void RenderRecording(const Rig& rig, const AviaryScene& scene,
                     const std::vector<BirdIdentity>& birds, const std::vector<FramePoses>& poses,
                     const RenderOptions& render, const RecordingWriteOptions& write,
                     std::uint64_t seed, const fs::path& out_dir) {
  // Everything that can be checked is checked before anything is written.
  render.Check();
  if (!(write.fps > 0) || !std::isfinite(write.fps)) {
    ThrowInput("recording fps {} is invalid: expected a positive number", write.fps);
  }
  if (write.threads < 0) ThrowInput("threads {} is invalid: expected >= 0", write.threads);
  if (rig.empty()) ThrowInput("render recording: the rig has no cameras");
  if (poses.empty()) ThrowInput("render recording: no frames of poses");
  for (std::size_t f = 0; f < poses.size(); ++f) {
    CheckFramePoses(poses[f], birds.size(), static_cast<long>(f), "poses");
  }
  for (const Camera& camera : rig.cameras()) {
    if (camera.name().empty() || camera.name().find_first_of("/\\") != std::string::npos) {
      ThrowInput("camera name '{}' cannot be used as a file name", camera.name());
    }
  }
  const char* extension = Extension(write.codec);
  MakeDirectory(out_dir);
  StagingDir staging(out_dir);
  const fs::path video_dir = staging.path() / "recording";
  const fs::path instance_dir = staging.path() / "instances";
  MakeDirectory(video_dir);
  if (write.write_instances) MakeDirectory(instance_dir);
  {
    const fs::path probe = staging.path() / (std::string("probe") + extension);
    const VideoSink sink(write.codec, probe, cv::Size(64, 48), write.fps);
    if (!sink.opened()) {
      ThrowInput(
          "video codec {} is not available in this OpenCV/FFmpeg build (cannot write {}); "
          "use ffv1",
          ToString(write.codec), probe.filename().string());
    }
  }

  RenderOptions options = render;
  options.fps = write.fps;
  tbb::task_arena arena(write.threads == 0 ? tbb::task_arena::automatic : write.threads);
  const long frames = static_cast<long>(poses.size());
  spdlog::info("render: {} views x {} frames ({}), {} birds -> {}", rig.size(), frames,
               ToString(write.codec), birds.size(), out_dir.string());
  Progress progress(frames * static_cast<long>(rig.size()));
  arena.execute([&] {
    const Renderer renderer(rig, scene, birds, options, seed);
    tbb::parallel_for(std::size_t{0}, rig.size(), [&](std::size_t c) {
      const Camera& camera = rig.cameras()[c];
      const fs::path video = video_dir / (camera.name() + extension);
      VideoSink writer(write.codec, video, cv::Size(camera.width(), camera.height()), write.fps);
      if (!writer.opened()) ThrowInput("cannot open {} for writing", video.string());
      std::unique_ptr<InstanceWriter> ids;
      if (write.write_instances) {
        ids = std::make_unique<InstanceWriter>(InstanceFilePath(instance_dir, camera.name()),
                                               camera.width(), camera.height());
      }
      long next = 0;
      // A few frames in flight per view: rendering in parallel, writing in order.
      tbb::parallel_pipeline(
          4, tbb::make_filter<void, long>(tbb::filter_mode::serial_in_order,
                                          [&](tbb::flow_control& flow) -> long {
                                            if (next >= frames) {
                                              flow.stop();
                                              return 0;
                                            }
                                            return next++;
                                          }) &
                 tbb::make_filter<long, RenderedFrame>(
                     tbb::filter_mode::parallel,
                     [&](long f) {
                       RenderedFrame out;
                       out.index = f;
                       const auto i = static_cast<std::size_t>(f);
                       renderer.Render(camera_t(static_cast<std::int64_t>(c)), frame_t(f),
                                       static_cast<double>(f) / write.fps, poses[i],
                                       poses[i == 0 ? 0 : i - 1], &out.image,
                                       ids ? &out.ids : nullptr);
                       return out;
                     }) &
                 tbb::make_filter<RenderedFrame, void>(tbb::filter_mode::serial_in_order,
                                                       [&](const RenderedFrame& frame) {
                                                         writer.Write(frame.image);
                                                         if (ids) ids->Write(frame.ids);
                                                         progress.Add();
                                                       }));
      writer.Close();
      if (ids) ids->Close();
      if (write.codec == VideoCodec::kFfv1) {
        MakeMatroskaUidsDeterministic(video, seed ^ (0x9e37ULL * (c + 1)));
      }
      std::string timestamps;
      for (long f = 0; f < frames; ++f) {
        timestamps += fmt::format("{} {}\n", f, static_cast<double>(f) / write.fps);
      }
      WriteFileAtomically(video_dir / (camera.name() + "_ts.txt"), timestamps);
    });
  });
  WriteFileAtomically(video_dir / "recording.toml", ManifestText(rig, write));

  // Into place: the previous outputs go into the staging directory and vanish with it.
  MoveIntoPlace(video_dir, out_dir / "recording", staging.path() / "old-recording");
  MakeDirectory(out_dir / "truth");
  if (write.write_instances) {
    MoveIntoPlace(instance_dir, out_dir / "truth" / "instances", staging.path() / "old-instances");
  } else if (fs::exists(out_dir / "truth" / "instances")) {
    // Maps of an earlier render would describe other videos.
    std::error_code error;
    fs::rename(out_dir / "truth" / "instances", staging.path() / "old-instances", error);
    if (error)
      ThrowInput("cannot remove stale {}: {}", (out_dir / "truth" / "instances").string(),
                 error.message());
  }
  spdlog::info("render: wrote {}", (out_dir / "recording").string());
}

}  // namespace aviary
