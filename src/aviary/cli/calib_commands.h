// Library functions behind `aviary calib ...`; the CLI only parses and checks arguments.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "aviary/calib/calibration_io.h"
#include "aviary/calib/rig_summary.h"
#include "aviary/geometry/synthetic_rig.h"

namespace aviary {

struct CalibConvertOptions {
  std::filesystem::path in;
  std::filesystem::path out;
  std::optional<CalibrationFormat> from;  // detected from `in` when empty
  std::optional<CalibrationFormat> to;    // from `out`'s extension when empty
};

struct CalibConvertResult {
  CalibrationFormat from = CalibrationFormat::kAnipose;
  CalibrationFormat to = CalibrationFormat::kAnipose;
  int cameras = 0;
  // Largest pixel difference, over every camera, between projecting sample points with the
  // calibration read from `in` and with the one read back from `out` (a self-check).
  double max_round_trip_px = 0;
};

// Reads `in`, writes `out` atomically, reads it back and checks it projects like `in`
// (InternalError if not, within 1e-6 px). `in` and `out` may not be the same file.
CalibConvertResult ConvertCalibration(const CalibConvertOptions& options);

struct CalibCheckOptions {
  std::filesystem::path calibration;
  std::optional<std::filesystem::path> recording;  // directory; checks videos when given
  RigSummaryOptions summary;
};

struct CalibCheckResult {
  RigSummary summary;
  std::vector<std::string> warnings;
  std::string text;  // what the command prints
};

CalibCheckResult CheckCalibration(const CalibCheckOptions& options);

// The reference aviary's rig (8 cameras at the corners of a 6 x 2.4 x 2.4 m box) at the given
// resolution, written in the format of `out`'s extension.
void WriteExampleCalibration(const BoxRigOptions& rig, const std::filesystem::path& out);

}  // namespace aviary
