// Lossless per-view instance maps (0 = no bird, k+1 = bird k) as one run-length file per
// camera, `<camera>.inst` (layout in docs/formats.md). Run-length coding is exact by
// construction, needs no codec, and instance maps are mostly runs of zeros, so a frame costs
// a few hundred bytes. Frames are appended one at a time (memory independent of length).
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace aviary {

// `instances_dir / (camera + ".inst")`.
std::filesystem::path InstanceFilePath(const std::filesystem::path& instances_dir,
                                       const std::string& camera);

// The cameras that have a `<camera>.inst` file in `instances_dir`, sorted by name (the
// directory must exist; the caller names it in its own message when it does not).
std::vector<std::string> InstanceFileCameras(const std::filesystem::path& instances_dir);

class InstanceWriter {
 public:
  // Creates (truncates) `path`; throws InputError if it cannot. The file is complete only
  // after Close(); write it under a temporary name if a reader may look meanwhile.
  InstanceWriter(const std::filesystem::path& path, int width, int height);
  // Appends one frame: CV_8UC1 of the writer's size.
  void Write(const cv::Mat& ids);
  // Writes the frame count into the header and closes; throws InputError on I/O failure.
  void Close();
  long frames() const { return frames_; }

 private:
  std::filesystem::path path_;
  std::ofstream out_;
  int width_, height_;
  long frames_ = 0;
  std::vector<std::uint8_t> buffer_;
};

class InstanceReader {
 public:
  // Opens `instances_dir/<camera>.inst` (InstanceFilePath); throws InputError naming the
  // file when it is missing or its header is not a version-1 instance file.
  InstanceReader(const std::filesystem::path& instances_dir, const std::string& camera);
  explicit InstanceReader(const std::filesystem::path& file);

  int width() const { return width_; }
  int height() const { return height_; }
  long frame_count() const { return frame_count_; }
  // Reads the next frame into `ids` (CV_8UC1); false after the last. Throws InputError on a
  // truncated or corrupt frame, naming the file and frame.
  bool Read(cv::Mat* ids);

 private:
  void Open();
  std::filesystem::path path_;
  std::ifstream in_;
  int width_ = 0, height_ = 0;
  long frame_count_ = 0, next_ = 0;
  std::vector<std::uint8_t> buffer_;
};

}  // namespace aviary
