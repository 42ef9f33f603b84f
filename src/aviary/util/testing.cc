#include "aviary/util/testing.h"

#include "aviary/util/error.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <stdexcept>

namespace aviary::testing {

TempDir::TempDir() {
  std::string pattern = (std::filesystem::temp_directory_path() / "aviary-test-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

std::filesystem::path SharedDataDir() {
#ifdef AVIARY_SHARED_DATA_DIR
  const std::filesystem::path dir = AVIARY_SHARED_DATA_DIR;
#else
  const std::filesystem::path dir = "../shared/data";
#endif
  if (!std::filesystem::is_directory(dir)) {
    ADD_FAILURE() << "shared test data not found at " << dir
                  << " (expected ../shared/data beside the project; set the environment "
                     "variable AVIARY_SHARED_DATA_DIR before configuring to point elsewhere)";
  }
  return dir;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace aviary::testing
