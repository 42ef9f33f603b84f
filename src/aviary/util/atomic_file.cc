#include "aviary/util/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <sstream>

#include "aviary/util/error.h"

namespace aviary {
namespace {

std::filesystem::path TempPathFor(const std::filesystem::path& path) {
  static std::atomic<int> counter{0};
  std::filesystem::path temp = path;
  temp += fmt::format(".tmp-{}-{}", ::getpid(), counter++);
  return temp;
}

}  // namespace

AtomicFile::AtomicFile(std::filesystem::path path)
    : path_(std::move(path)), temp_path_(TempPathFor(path_)) {
  const auto parent = path_.parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent)) {
    ThrowInput("cannot write {}: directory {} does not exist", path_.string(), parent.string());
  }
  stream_.open(temp_path_, std::ios::out | std::ios::trunc | std::ios::binary);
  if (!stream_) {
    ThrowInput("cannot write {}: {}", path_.string(), std::strerror(errno));
  }
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    stream_.close();
    std::error_code ignored;
    std::filesystem::remove(temp_path_, ignored);
  }
}

void AtomicFile::Commit() {
  AVIARY_CHECK(!committed_);
  stream_.flush();
  if (!stream_) ThrowInput("cannot write {}: write failed (disk full?)", path_.string());
  stream_.close();
  std::error_code error;
  std::filesystem::rename(temp_path_, path_, error);
  if (error) ThrowInput("cannot write {}: {}", path_.string(), error.message());
  committed_ = true;
}

void WriteFileAtomically(const std::filesystem::path& path, std::string_view contents) {
  AtomicFile file(path);
  file.stream().write(contents.data(), static_cast<std::streamsize>(contents.size()));
  file.Commit();
}

std::string ReadTextFile(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) ThrowInput("{}: file not found", path.string());
  if (std::filesystem::is_directory(path)) {
    ThrowInput("{}: is a directory, expected a file", path.string());
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInput("{}: cannot open: {}", path.string(), std::strerror(errno));
  std::ostringstream contents;
  contents << in.rdbuf();
  if (in.bad()) ThrowInput("{}: read failed", path.string());
  return contents.str();
}

}  // namespace aviary
