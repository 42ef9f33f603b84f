// Writing outputs so that a failure never leaves a half-written file behind: write to a
// temporary file beside the target, then rename it over the target once complete.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace aviary {

// An output file that appears under its final name only when Commit() succeeds. If the
// object is destroyed without Commit() (an exception on the way), the temporary is removed
// and any existing file at the target path is left untouched.
class AtomicFile {
 public:
  // Opens "<path>.tmp-<pid>-<n>" for writing; throws InputError if it cannot be created.
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ofstream& stream() { return stream_; }
  const std::filesystem::path& path() const { return path_; }

  // Flushes, checks the stream, renames to the final path. Throws InputError on failure.
  void Commit();

 private:
  std::filesystem::path path_;
  std::filesystem::path temp_path_;
  std::ofstream stream_;
  bool committed_ = false;
};

// An output directory that appears under its final name only when Commit() succeeds: its
// contents are written into a temporary sibling (".<name>.tmp-<pid>"), removed if the
// object is destroyed first. The target must not exist, or be an empty directory
// (InputError otherwise: nothing already written is touched).
class AtomicDirectory {
 public:
  explicit AtomicDirectory(std::filesystem::path target);
  ~AtomicDirectory();
  AtomicDirectory(const AtomicDirectory&) = delete;
  AtomicDirectory& operator=(const AtomicDirectory&) = delete;
  // Where to write the contents.
  const std::filesystem::path& path() const { return path_; }
  void Commit();

 private:
  std::filesystem::path target_, path_;
  bool committed_ = false;
};

// Writes `contents` to `path` atomically (see AtomicFile).
void WriteFileAtomically(const std::filesystem::path& path, std::string_view contents);

// Reads a whole text file; throws InputError naming the file if it cannot be read.
std::string ReadTextFile(const std::filesystem::path& path);

}  // namespace aviary
