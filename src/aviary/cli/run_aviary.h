// For the CLI's end-to-end tests: runs the `aviary` binary as a user would, as a child
// process, with stdout and stderr captured.
#pragma once

#include <cstdlib>
#include <string>

#include <fmt/format.h>

#include "aviary/util/atomic_file.h"
#include "aviary/util/testing.h"

namespace aviary::testing {

struct RunResult {
  int status = -1;  // exit status (-1 when killed by a signal)
  std::string out, err;
};

// Runs a shell command line (no redirections of its own) with its output in files of `dir`.
inline RunResult RunShell(const TempDir& dir, const std::string& command_line) {
  const auto out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string command =
      fmt::format("{} >'{}' 2>'{}'", command_line, out.string(), err.string());
  const int raw = std::system(command.c_str());
  RunResult result;
  result.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  result.out = ReadTextFile(out);
  result.err = ReadTextFile(err);
  return result;
}

// Runs `aviary <args>` (args as on a shell command line) with its output in files of `dir`.
inline RunResult RunAviary(const TempDir& dir, const std::string& args) {
  return RunShell(dir, fmt::format("'{}' {}", AVIARY_CLI_PATH, args));
}

}  // namespace aviary::testing
