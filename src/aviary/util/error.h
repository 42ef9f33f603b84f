// Error types shared by every module. Bad user input (files, options, command lines) is an
// InputError whose message names the file, line or field and what was expected; the CLI
// catches it once, prints it and exits non-zero. Broken internal invariants use AVIARY_CHECK.
#pragma once

#include <stdexcept>
#include <string>

#include <fmt/format.h>

namespace aviary {

// A problem with what the user gave us: a file, an option, a command line.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A broken internal invariant: a bug in Aviary, not in the input.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

// Throws InputError with a fmt-formatted message.
template <typename... Args>
[[noreturn]] void ThrowInput(fmt::format_string<Args...> format, Args&&... args) {
  throw InputError(fmt::format(format, std::forward<Args>(args)...));
}

}  // namespace aviary

#define AVIARY_CHECK(condition)                                                            \
  do {                                                                                     \
    if (!(condition)) {                                                                    \
      throw ::aviary::InternalError(                                                       \
          ::fmt::format("internal check failed at {}:{}: {}", __FILE__, __LINE__, #condition)); \
    }                                                                                      \
  } while (false)
