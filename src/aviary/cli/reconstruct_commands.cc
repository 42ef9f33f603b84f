// `aviary reconstruct`: 3D candidates from a recording's detections (docs/reconstruct.md).
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "aviary/calib/calibration_io.h"
#include "aviary/cli/command.h"
#include "aviary/cli/stage_options.h"
#include "aviary/detect/detect_recording.h"
#include "aviary/io/recording.h"
#include "aviary/reconstruct/reconstructor.h"
#include "aviary/reconstruct/truth_detections.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"

namespace aviary::cli {
namespace {

namespace fs = std::filesystem;

// Removes a temporary file when the command ends, however it ends.
struct RemoveOnExit {
  fs::path path;
  ~RemoveOnExit() {
    std::error_code ignored;
    if (!path.empty()) fs::remove(path, ignored);
  }
};

std::string PlyText(const FramePoints& p) {
  std::ostringstream out;
  out << "ply\nformat ascii 1.0\ncomment aviary reconstruct --dump-points " << p.frame.value()
      << " (after the ghost filter; label -1 = DBSCAN noise)\nelement vertex " << p.points.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nproperty int label\nend_header\n";
  for (std::size_t k = 0; k < p.points.size(); ++k) {
    out << fmt::format("{} {} {} {}\n", p.points[k].x(), p.points[k].y(), p.points[k].z(),
                       p.labels[k]);
  }
  return out.str();
}

class Reconstruct : public Command {
 public:
  void Register(OptionRegistry& r) override {
    ReconstructOptions& o = options_;
    r.Add("recording", &recording_,
          "recording directory (docs/formats.md); detected first when no --detections is given");
    r.Required(r.Add("calibration", &calibration_, "rig calibration (anipose TOML, Kalibr or OpenCV YAML)"));
    r.Add("method", &method_, "pointcloud (the paper's) or stereo (mask centroids, Ling et al. 2018)");
    r.Add("detections", &detections_, "detections.rle to reconstruct (aviary detect --out)");
    r.Add("truth_instances", &truth_instances_,
          "reconstruct from a simulated dataset's truth instance maps (DIR/truth/instances) "
          "instead of detections: perfect masks, to score reconstruction alone");
    r.Required(r.Add("out", &out_, "candidates file to write (candidates.csv, docs/formats.md)"));
    r.Add("dump_points", &dump_points_,
          "write this frame's pointcloud (after the ghost filter) to --points-out (-1: none)");
    r.Add("points_out", &points_out_, "ASCII PLY file for --dump-points (x y z label)");
    RegisterReconstructOptions(r, &o);
    r.Add("keep_detections", &keep_detections_,
          "keep the detections made first (without --detections) in this file");
    r.Add("max_pixels", &max_pixels_,
          "pixel cap per mask of the detection run first without --detections, and of "
          "--truth-instances masks");
  }

  void Run(const OptionRegistry& r) override {
    const ReconstructMethod method = ParseReconstructMethod(method_);
    options_.Check();
    if (!detections_.empty() && !truth_instances_.empty()) {
      ThrowInput("give --detections or --truth-instances, not both");
    }
    if (detections_.empty() && truth_instances_.empty() && recording_.empty()) {
      ThrowInput("give --recording (detected first), --detections or --truth-instances");
    }
    if (dump_points_ >= 0 && points_out_.empty()) ThrowInput("--dump-points needs --points-out FILE");
    if (dump_points_ >= 0 && method != ReconstructMethod::kPointcloud) {
      ThrowInput("--dump-points: only the pointcloud method has a pointcloud");
    }
    if (fs::is_directory(out_)) ThrowInput("--out {} is a directory", out_.string());
    const Rig rig = ReadCalibration(calibration_);
    fs::path detections = detections_;
    RemoveOnExit temporary;
    if (detections.empty()) {
      if (keep_detections_.empty()) {
        temporary.path = out_.string() + fmt::format(".detections-{}.rle", ::getpid());
        detections = temporary.path;
      } else {
        detections = keep_detections_;
      }
      if (!truth_instances_.empty()) {
        // The dataset's cameras (one instance file each), whatever the calibration holds: a
        // calibration that lacks one of them is an error, as for detections.
        const fs::path dir = truth_instances_ / "truth" / "instances";
        if (!fs::is_directory(dir)) {
          ThrowInput("--truth-instances: {} does not exist (a dataset simulated with "
                     "--no-render has no instance maps)",
                     dir.string());
        }
        const std::vector<std::string> names = InstanceFileCameras(dir);
        TruthDetectionOptions t;
        t.max_pixels = max_pixels_;
        const long frames =
            WriteTruthDetections(dir, names, t, detections);
        spdlog::info("reconstruct: {} frames of truth masks from {}", frames,
                     truth_instances_.string());
      } else {
        const Recording recording = Recording::Open(recording_);
        DetectRecordingOptions d;
        d.motion.max_pixels = max_pixels_;
        spdlog::info("reconstruct: no --detections: background-subtraction detection first");
        long next = 0;
        DetectRecording(recording, detections, d, [&](long done, long total) {
          if (done * 10 >= next * total || done == total) {
            spdlog::info("detect: {} of {} frames ({}%)", done, total, done * 100 / total);
            next = done * 10 / total + 1;
          }
        });
      }
    }
    long next_report = 0;
    const auto progress = [&](long done, long total) {
      if (done * 10 >= next_report * total || done == total) {
        spdlog::info("reconstruct: {} of {} frames ({}%)", done, total, done * 100 / total);
        next_report = done * 10 / total + 1;
      }
    };
    bool dumped = false;
    std::function<void(const FramePoints&)> dump;
    if (dump_points_ >= 0) {
      dump = [&](const FramePoints& p) {
        if (p.frame.value() != dump_points_) return;
        WriteFileAtomically(points_out_, PlyText(p));
        dumped = true;
      };
    }
    const ReconstructSummary summary =
        ReconstructDetections(detections, rig, method, options_, out_, progress, dump);
    if (dump_points_ >= 0 && !dumped) {
      ThrowInput("--dump-points {}: no such frame in {}", dump_points_, detections.string());
    }
    r.WriteEffective(EffectiveOptionsPathFor(out_, false));
    fmt::print("wrote {}: {} frames, {} candidates ({:.2f} per frame), method {}\n", out_.string(),
               summary.frames, summary.candidates,
               summary.frames ? double(summary.candidates) / summary.frames : 0.0, ToString(method));
    if (summary.cnn_masks_on_occluders > 0) {
      fmt::print("{} CNN masks on the occluders' silhouettes left out (--occluder-mask-share {})\n",
                 summary.cnn_masks_on_occluders, options_.occluder_mask_share);
    }
  }

 private:
  fs::path recording_, calibration_, detections_, truth_instances_, out_, points_out_,
      keep_detections_;
  std::string method_ = "pointcloud";
  long dump_points_ = -1;
  int max_pixels_ = MotionDetectorOptions{}.max_pixels;
  ReconstructOptions options_;
};

}  // namespace

std::vector<CommandSpec> ReconstructCommands() {
  return {
      Spec<Reconstruct>("reconstruct",
                        "3D candidates (pointcloud or stereo) from the detections of every view"),
  };
}

}  // namespace aviary::cli
