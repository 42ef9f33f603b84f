// Reading and writing rig calibrations. Three formats are read: Kalibr "camchain" YAML,
// anipose calibration.toml and OpenCV FileStorage YAML (ours: a list of cameras; also a
// single camera's calibrateCamera output). All three are written, anipose TOML being the
// one Aviary itself produces. Every reader validates what it reads (finite positive focal
// lengths, finite values, orthonormal rotations, unique names) and throws InputError naming
// the file, the camera and the field. Layouts: docs/formats.md.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "aviary/geometry/rig.h"

namespace aviary {

enum class CalibrationFormat { kAnipose, kKalibr, kOpenCv };

const char* ToString(CalibrationFormat format);
// "anipose", "kalibr" or "opencv"; InputError otherwise.
CalibrationFormat ParseCalibrationFormat(std::string_view name);

// Format of an existing file: ".toml" is anipose; ".yaml"/".yml" are told apart by content
// (OpenCV FileStorage begins with "%YAML:1.0"). InputError for other extensions.
CalibrationFormat DetectCalibrationFormat(const std::filesystem::path& path);
// Format to write to `path`: ".toml" anipose; ".yaml"/".yml" OpenCV, unless the file name
// contains "camchain" (Kalibr's own naming), then Kalibr.
CalibrationFormat OutputCalibrationFormat(const std::filesystem::path& path);

// Reads and validates a calibration (format detected when not given).
Rig ReadCalibration(const std::filesystem::path& path,
                    std::optional<CalibrationFormat> format = std::nullopt);

// Writes atomically. Kalibr's radtan model has no k3: a camera with k3 != 0 cannot be
// written as Kalibr and gives InputError (nothing is written).
void WriteCalibration(const Rig& rig, const std::filesystem::path& path, CalibrationFormat format);

// Format-specific entry points (used by the above; text in, text out, for tests).
Rig ParseKalibr(const std::string& text, const std::string& source);
Rig ParseAnipose(const std::string& text, const std::string& source);
Rig ParseOpenCvYaml(const std::string& text, const std::string& source);
std::string FormatKalibr(const Rig& rig);
std::string FormatAnipose(const Rig& rig);
std::string FormatOpenCvYaml(const Rig& rig);

}  // namespace aviary
