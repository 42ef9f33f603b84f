// Test helpers shared by every module's tests: a fresh temporary directory per test.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace aviary::testing {

// Creates a new empty directory under the system temp dir, removed in the destructor.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// Runs `f` and returns the message of the InputError it throws, or "(no error)"; other
// exceptions pass through (a test expecting a clear message must not get a crash).
std::string ErrorOf(const std::function<void()>& f);

// Path of the shared third-party data (../shared/data); fails the test loudly if absent.
std::filesystem::path SharedDataDir();

}  // namespace aviary::testing
