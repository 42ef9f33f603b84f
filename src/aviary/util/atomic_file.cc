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

AtomicDirectory::AtomicDirectory(std::filesystem::path target) : target_(std::move(target)) {
  namespace fs = std::filesystem;
  const fs::path parent = target_.has_parent_path() ? target_.parent_path() : fs::path(".");
  if (!fs::is_directory(parent)) {
    ThrowInput("{}: the parent directory does not exist", target_.string());
  }
  if (fs::exists(target_) && !(fs::is_directory(target_) && fs::is_empty(target_))) {
    ThrowInput("{}: already exists and is not empty; choose another output or remove it",
               target_.string());
  }
  path_ = parent / fmt::format(".{}.tmp-{}", target_.filename().string(), ::getpid());
  std::error_code ec;
  fs::remove_all(path_, ec);
  if (!fs::create_directories(path_, ec)) {
    ThrowInput("{}: cannot create a directory here: {}", path_.string(), ec.message());
  }
}

AtomicDirectory::~AtomicDirectory() {
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
}

void AtomicDirectory::Commit() {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(target_)) fs::remove(target_, ec);  // an empty directory (checked above)
  fs::rename(path_, target_, ec);
  if (ec) {
    ThrowInput("{}: cannot move the finished output into place: {}", target_.string(),
               ec.message());
  }
  committed_ = true;
}

}  // namespace aviary
