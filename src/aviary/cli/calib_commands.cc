#include "aviary/cli/calib_commands.h"

#include <random>

#include <spdlog/spdlog.h>

#include "aviary/io/recording.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;

// Largest difference, in pixels, between two rigs' projections of points each camera sees
// (seeded pseudo-random points in front of every camera, 1 to 10 m deep).
double MaxProjectionDifference(const Rig& a, const Rig& b) {
  if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst = 0;
  for (std::size_t c = 0; c < a.size(); ++c) {
    const Camera& ca = a.cameras()[c];
    const Camera& cb = b.cameras()[c];
    if (ca.name() != cb.name()) return std::numeric_limits<double>::infinity();
    const Intrinsics& in = ca.intrinsics();
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector2d pixel(u(rng) * (in.width - 1), u(rng) * (in.height - 1));
      const auto ray = ca.Unproject(pixel);
      if (!ray) continue;
      const Eigen::Vector3d x = ray->origin + (1.0 + 9.0 * u(rng)) * ray->direction;
      const auto pa = ca.Project(x);
      const auto pb = cb.Project(x);
      if (!pa || !pb) return std::numeric_limits<double>::infinity();
      worst = std::max(worst, (*pa - *pb).norm());
    }
  }
  return worst;
}

}  // namespace

CalibConvertResult ConvertCalibration(const CalibConvertOptions& options) {
  std::error_code ec;
  if (fs::exists(options.out) && fs::equivalent(options.in, options.out, ec)) {
    ThrowInput("calib convert: --in and --out are the same file ({}); write to a new file",
               options.in.string());
  }
  CalibConvertResult result;
  result.from = options.from ? *options.from : DetectCalibrationFormat(options.in);
  result.to = options.to ? *options.to : OutputCalibrationFormat(options.out);
  const Rig rig = ReadCalibration(options.in, result.from);
  WriteCalibration(rig, options.out, result.to);
  const Rig back = ReadCalibration(options.out, result.to);
  result.cameras = static_cast<int>(rig.size());
  result.max_round_trip_px = MaxProjectionDifference(rig, back);
  if (!(result.max_round_trip_px <= 1e-6)) {
    throw InternalError(fmt::format("calib convert: {} reads back differently from {} ({} px)",
                                    options.out.string(), options.in.string(),
                                    result.max_round_trip_px));
  }
  return result;
}

CalibCheckResult CheckCalibration(const CalibCheckOptions& options) {
  CalibCheckResult result;
  const Rig rig = ReadCalibration(options.calibration);
  result.summary = SummarizeRig(rig, options.summary);
  result.text = fmt::format("calibration {} ({})\n", options.calibration.string(),
                            ToString(DetectCalibrationFormat(options.calibration)));
  result.text += FormatRigSummary(result.summary);
  if (options.recording) {
    const Recording recording = Recording::Open(*options.recording);
    result.warnings = CheckRecordingAgainstRig(recording, rig);
    result.text += fmt::format("\nrecording {}: {} videos, {} frames in common at {:.3g} Hz\n",
                               options.recording->string(), recording.cameras().size(),
                               recording.common_frame_count(), recording.fps());
    for (const auto& camera : recording.cameras()) {
      result.text += fmt::format("  {:<10} {}x{} {:>8} frames  {}{}\n", camera.name, camera.width,
                                 camera.height, camera.frame_count, camera.video.filename().string(),
                                 camera.timestamps_file ? "  (timestamps)" : "");
    }
    result.text += result.warnings.empty() ? "every camera has a video of its calibrated size\n"
                                           : fmt::format("{} warning(s)\n", result.warnings.size());
  }
  for (const auto& sm : result.summary.cameras) {
    bool seen = false;
    for (const auto& pair : result.summary.pairs) {
      const auto& a = result.summary.cameras[pair.a.value()].name;
      const auto& b = result.summary.cameras[pair.b.value()].name;
      if ((a == sm.name || b == sm.name) && pair.overlap()) seen = true;
    }
    if (!seen && result.summary.cameras.size() > 1) {
      result.warnings.push_back(fmt::format(
          "camera '{}' shares its view with no other camera: nothing it sees can be "
          "triangulated",
          sm.name));
    }
  }
  return result;
}

void WriteExampleCalibration(const BoxRigOptions& rig, const fs::path& out) {
  WriteCalibration(MakeBoxRig(rig), out, OutputCalibrationFormat(out));
}

}  // namespace aviary
