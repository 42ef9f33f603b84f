#include "aviary/calib/calibration_io.h"

#include <spdlog/spdlog.h>

#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool IsYamlExtension(const std::string& ext) { return ext == ".yaml" || ext == ".yml"; }

// A camera centre kilometres from the origin almost always means the file is in mm
// (anipose's default board units); say so instead of failing later in strange ways.
void WarnAboutUnits(const Rig& rig, const std::filesystem::path& path) {
  for (const Camera& camera : rig.cameras()) {
    if (camera.CentreInWorld().norm() > 100.0) {
      spdlog::warn("{}: camera '{}' is {:.0f} units from the origin; Aviary expects metres (is "
                   "the file in millimetres?)",
                   path.string(), camera.name(), camera.CentreInWorld().norm());
      return;
    }
  }
}

}  // namespace

const char* ToString(CalibrationFormat format) {
  switch (format) {
    case CalibrationFormat::kAnipose:
      return "anipose";
    case CalibrationFormat::kKalibr:
      return "kalibr";
    case CalibrationFormat::kOpenCv:
      return "opencv";
  }
  return "unknown";
}

CalibrationFormat ParseCalibrationFormat(std::string_view name) {
  const std::string lower = Lower(std::string(name));
  if (lower == "anipose" || lower == "toml") return CalibrationFormat::kAnipose;
  if (lower == "kalibr") return CalibrationFormat::kKalibr;
  if (lower == "opencv") return CalibrationFormat::kOpenCv;
  ThrowInput("unknown calibration format '{}'; expected anipose, kalibr or opencv", name);
}

CalibrationFormat DetectCalibrationFormat(const std::filesystem::path& path) {
  const std::string ext = Lower(path.extension().string());
  if (ext == ".toml") return CalibrationFormat::kAnipose;
  if (IsYamlExtension(ext)) {
    const std::string text = ReadTextFile(path);
    return text.rfind("%YAML:", 0) == 0 ? CalibrationFormat::kOpenCv : CalibrationFormat::kKalibr;
  }
  ThrowInput("{}: cannot tell the calibration format from the extension '{}'; expected .toml "
             "(anipose) or .yaml/.yml (Kalibr or OpenCV), or give the format explicitly",
             path.string(), ext);
}

CalibrationFormat OutputCalibrationFormat(const std::filesystem::path& path) {
  const std::string ext = Lower(path.extension().string());
  if (ext == ".toml") return CalibrationFormat::kAnipose;
  if (IsYamlExtension(ext)) {
    return Lower(path.filename().string()).find("camchain") != std::string::npos
               ? CalibrationFormat::kKalibr
               : CalibrationFormat::kOpenCv;
  }
  ThrowInput("{}: cannot tell the calibration format from the extension '{}'; expected .toml or "
             ".yaml/.yml, or give the format explicitly",
             path.string(), ext);
}

Rig ReadCalibration(const std::filesystem::path& path, std::optional<CalibrationFormat> format) {
  const std::string text = ReadTextFile(path);
  const CalibrationFormat f = format ? *format : DetectCalibrationFormat(path);
  Rig rig;
  try {
    switch (f) {
      case CalibrationFormat::kAnipose:
        rig = ParseAnipose(text, path.string());
        break;
      case CalibrationFormat::kKalibr:
        rig = ParseKalibr(text, path.string());
        break;
      case CalibrationFormat::kOpenCv:
        rig = ParseOpenCvYaml(text, path.string());
        break;
    }
  } catch (const InputError& e) {
    const std::string message = e.what();
    // Rig's duplicate-name error does not know the file.
    if (message.rfind(path.string(), 0) == 0) throw;
    throw InputError(fmt::format("{}: {}", path.string(), message));
  }
  WarnAboutUnits(rig, path);
  return rig;
}

void WriteCalibration(const Rig& rig, const std::filesystem::path& path, CalibrationFormat format) {
  std::string text;
  switch (format) {
    case CalibrationFormat::kAnipose:
      text = FormatAnipose(rig);
      break;
    case CalibrationFormat::kKalibr:
      text = FormatKalibr(rig);
      break;
    case CalibrationFormat::kOpenCv:
      text = FormatOpenCvYaml(rig);
      break;
  }
  WriteFileAtomically(path, text);
}

}  // namespace aviary
