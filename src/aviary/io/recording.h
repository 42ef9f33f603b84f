// A recording: one video per camera plus optional per-camera timestamps, found in a
// directory either through a manifest (`recording.toml`, docs/formats.md) or by naming
// convention (`<camera>.mkv|mp4|avi|mov`, `<camera>_ts.txt`). Opening probes every video
// (frame size, frame count, rate) without decoding the whole file, and validates the
// timestamp files, so that a bad recording fails before any work is done.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "aviary/geometry/rig.h"

namespace aviary {

struct RecordingCamera {
  std::string name;
  std::filesystem::path video;
  std::optional<std::filesystem::path> timestamps_file;
  int width = 0;
  int height = 0;
  long frame_count = 0;  // as probed (container metadata, counted when the container has none)
  double fps = 0;        // as stored in the container (0 when unknown)
  std::vector<double> timestamps;  // seconds, one per frame, when a timestamp file exists
};

class Recording {
 public:
  // Opens `dir`: reads `dir/recording.toml` when present, else finds videos by name.
  // Throws InputError naming the file and what is wrong (no videos, a video that cannot be
  // opened, a timestamp file whose lines are malformed, not increasing, or whose count
  // differs from the video's frame count).
  static Recording Open(const std::filesystem::path& dir);

  const std::filesystem::path& dir() const { return dir_; }
  const std::vector<RecordingCamera>& cameras() const { return cameras_; }
  const RecordingCamera* Find(const std::string& name) const;
  // Calibration named by the manifest (absolute), if any.
  const std::optional<std::filesystem::path>& calibration() const { return calibration_; }
  // Frame rate: the manifest's, else the first video's container rate.
  double fps() const { return fps_; }
  // Frames every camera has (the smallest frame count).
  long common_frame_count() const;

 private:
  std::filesystem::path dir_;
  std::vector<RecordingCamera> cameras_;
  std::optional<std::filesystem::path> calibration_;
  double fps_ = 0;
};

// Checks that every camera of `rig` has a video in `recording` whose frame size matches
// the calibration. A height mismatch, or a width off by more than `width_tolerance_px`, is
// an InputError naming the camera, both sizes and the files; a width off by less (a known
// quirk of real Kalibr camchain files, which sometimes state 1920 for 1916-pixel videos) is
// returned as a warning. Videos of cameras the rig does not have are warnings too.
std::vector<std::string> CheckRecordingAgainstRig(const Recording& recording, const Rig& rig,
                                                  int width_tolerance_px = 8);

// Parses a timestamp file ("<frame> <time>" per line; '#' comments and blank lines
// allowed; frames 0..n-1 in order; times finite and strictly increasing).
std::vector<double> ReadTimestampFile(const std::filesystem::path& path);

}  // namespace aviary
