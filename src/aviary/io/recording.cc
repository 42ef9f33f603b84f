#include "aviary/io/recording.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <opencv2/videoio.hpp>
#include <spdlog/spdlog.h>
#include <toml++/toml.h>

#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"
#include "aviary/util/toml_file.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;

constexpr const char* kManifestName = "recording.toml";
const char* const kVideoExtensions[] = {".mkv", ".mp4", ".avi", ".mov"};

bool IsVideo(const fs::path& path) {
  const std::string ext = path.extension().string();
  return std::any_of(std::begin(kVideoExtensions), std::end(kVideoExtensions),
                     [&](const char* e) { return ext == e; });
}

// Probes size, frame count and rate. Counts frames by grabbing when the container does not
// say (CAP_PROP_FRAME_COUNT <= 0), which only happens with raw streams.
void Probe(RecordingCamera& camera) {
  if (!fs::exists(camera.video)) {
    ThrowInput("{}: video of camera '{}' does not exist", camera.video.string(), camera.name);
  }
  cv::VideoCapture capture(camera.video.string(), cv::CAP_FFMPEG);
  if (!capture.isOpened()) {
    ThrowInput("{}: cannot open the video of camera '{}' (not a video, or a codec FFmpeg lacks)",
               camera.video.string(), camera.name);
  }
  camera.width = static_cast<int>(capture.get(cv::CAP_PROP_FRAME_WIDTH));
  camera.height = static_cast<int>(capture.get(cv::CAP_PROP_FRAME_HEIGHT));
  camera.fps = capture.get(cv::CAP_PROP_FPS);
  if (!std::isfinite(camera.fps) || camera.fps < 0) camera.fps = 0;
  const double count = capture.get(cv::CAP_PROP_FRAME_COUNT);
  if (count > 0 && std::isfinite(count)) {
    camera.frame_count = static_cast<long>(std::llround(count));
  } else {
    long n = 0;
    while (capture.grab()) ++n;
    camera.frame_count = n;
  }
  if (camera.width <= 0 || camera.height <= 0 || camera.frame_count <= 0) {
    ThrowInput("{}: video of camera '{}' has no frames ({}x{}, {} frames)", camera.video.string(),
               camera.name, camera.width, camera.height, camera.frame_count);
  }
}

void LoadTimestamps(RecordingCamera& camera) {
  if (!camera.timestamps_file) return;
  camera.timestamps = ReadTimestampFile(*camera.timestamps_file);
  if (static_cast<long>(camera.timestamps.size()) != camera.frame_count) {
    ThrowInput("{}: {} timestamps for camera '{}', but its video {} has {} frames",
               camera.timestamps_file->string(), camera.timestamps.size(), camera.name,
               camera.video.string(), camera.frame_count);
  }
}

std::string RequireString(const toml::table& table, const char* key, const std::string& where) {
  const auto* node = table.get(key);
  if (!node) ThrowInput("{}: missing key '{}'", where, key);
  auto value = node->value_exact<std::string>();
  if (!value || value->empty()) {
    ThrowInput("{}: key '{}' must be a non-empty string", where, key);
  }
  return *value;
}

}  // namespace

std::vector<double> ReadTimestampFile(const fs::path& path) {
  const std::string text = ReadTextFile(path);
  std::istringstream in(text);
  std::string line;
  std::vector<double> times;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream fields(line);
    long frame = 0;
    std::string time_text, rest;
    if (!(fields >> frame >> time_text) || (fields >> rest)) {
      ThrowInput("{}:{}: expected '<frame> <time in seconds>', got '{}'", path.string(),
                 line_number, line);
    }
    char* end = nullptr;
    const double time = std::strtod(time_text.c_str(), &end);
    if (end == time_text.c_str() || *end != '\0' || !std::isfinite(time)) {
      ThrowInput("{}:{}: time '{}' is not a finite number", path.string(), line_number,
                 time_text);
    }
    if (frame != static_cast<long>(times.size())) {
      ThrowInput("{}:{}: expected frame {}, got {} (frames must be 0, 1, 2, ... in order)",
                 path.string(), line_number, times.size(), frame);
    }
    if (!times.empty() && !(time > times.back())) {
      ThrowInput("{}:{}: time {} is not after the previous frame's {}", path.string(),
                 line_number, time, times.back());
    }
    times.push_back(time);
  }
  if (times.empty()) ThrowInput("{}: no timestamps", path.string());
  return times;
}

Recording Recording::Open(const fs::path& dir) {
  if (!fs::is_directory(dir)) {
    ThrowInput("{}: recording directory does not exist (or is not a directory)", dir.string());
  }
  Recording recording;
  recording.dir_ = dir;
  const fs::path manifest = dir / kManifestName;
  if (fs::exists(manifest)) {
    const toml::table root = ReadTomlFile(manifest);
    const auto version = root["format_version"].value_exact<int64_t>();
    if (!version) ThrowInput("{}: missing integer key 'format_version'", manifest.string());
    if (*version != 1) {
      ThrowInput("{}: format_version {} is not supported (this Aviary reads 1)",
                 manifest.string(), *version);
    }
    if (const auto* fps = root.get("fps")) {
      const auto value = fps->value<double>();
      if (!fps->is_number() || !value || !std::isfinite(*value) || *value <= 0) {
        ThrowInput("{}: 'fps' must be a positive number", manifest.string());
      }
      recording.fps_ = *value;
    }
    if (root.contains("calibration")) {
      recording.calibration_ =
          dir / RequireString(root, "calibration", manifest.string());
    }
    const auto* cameras = root["camera"].as_array();
    if (!cameras || cameras->empty()) {
      ThrowInput("{}: no [[camera]] entries", manifest.string());
    }
    int index = 0;
    for (const auto& node : *cameras) {
      const std::string where = fmt::format("{}: [[camera]] #{}", manifest.string(), index++);
      const auto* table = node.as_table();
      if (!table) ThrowInput("{}: not a table", where);
      RecordingCamera camera;
      camera.name = RequireString(*table, "name", where);
      camera.video = dir / RequireString(*table, "video", where);
      if (table->contains("timestamps")) {
        camera.timestamps_file = dir / RequireString(*table, "timestamps", where);
      }
      recording.cameras_.push_back(std::move(camera));
    }
  } else {
    std::vector<fs::path> videos;
    for (const auto& entry : fs::directory_iterator(dir)) {
      if (entry.is_regular_file() && IsVideo(entry.path())) videos.push_back(entry.path());
    }
    std::sort(videos.begin(), videos.end());
    if (videos.empty()) {
      ThrowInput("{}: no {} and no videos (.mkv, .mp4, .avi, .mov) in the directory",
                 dir.string(), kManifestName);
    }
    for (const auto& video : videos) {
      RecordingCamera camera;
      camera.name = video.stem().string();
      camera.video = video;
      const fs::path ts = dir / (camera.name + "_ts.txt");
      if (fs::exists(ts)) camera.timestamps_file = ts;
      recording.cameras_.push_back(std::move(camera));
    }
  }
  std::set<std::string> names;
  for (auto& camera : recording.cameras_) {
    if (!names.insert(camera.name).second) {
      ThrowInput("{}: camera '{}' appears twice", dir.string(), camera.name);
    }
    Probe(camera);
    LoadTimestamps(camera);
  }
  if (recording.fps_ == 0) recording.fps_ = recording.cameras_.front().fps;
  return recording;
}

const RecordingCamera* Recording::Find(const std::string& name) const {
  for (const auto& camera : cameras_) {
    if (camera.name == name) return &camera;
  }
  return nullptr;
}

long Recording::common_frame_count() const {
  long n = cameras_.empty() ? 0 : cameras_.front().frame_count;
  for (const auto& camera : cameras_) n = std::min(n, camera.frame_count);
  return n;
}

std::vector<std::string> CheckRecordingAgainstRig(const Recording& recording, const Rig& rig,
                                                  int width_tolerance_px) {
  std::vector<std::string> warnings;
  for (const Camera& camera : rig.cameras()) {
    const RecordingCamera* video = recording.Find(camera.name());
    if (!video) {
      ThrowInput("{}: no video for camera '{}' of the calibration", recording.dir().string(),
                 camera.name());
    }
    const Intrinsics& in = camera.intrinsics();
    const int dw = std::abs(in.width - video->width);
    if (in.height != video->height || dw > width_tolerance_px) {
      ThrowInput(
          "camera '{}': the calibration says {}x{} but the video {} is {}x{} (a calibration "
          "made at another resolution cannot be used; recalibrate or rescale it)",
          camera.name(), in.width, in.height, video->video.string(), video->width, video->height);
    }
    if (dw != 0) {
      warnings.push_back(fmt::format(
          "camera '{}': the calibration says width {} but the video {} is {} pixels wide; "
          "accepted (within {} px, a known quirk of camchain files)",
          camera.name(), in.width, video->video.string(), video->width, width_tolerance_px));
    }
  }
  for (const auto& video : recording.cameras()) {
    if (!rig.Find(video.name)) {
      warnings.push_back(fmt::format("video {} (camera '{}') has no camera in the calibration",
                                     video.video.string(), video.name));
    }
  }
  const long common = recording.common_frame_count();
  for (const auto& video : recording.cameras()) {
    if (video.frame_count != common) {
      warnings.push_back(fmt::format("camera '{}' has {} frames, others only {}; the extra frames "
                                     "are not used",
                                     video.name, video.frame_count, common));
    }
  }
  return warnings;
}

}  // namespace aviary
