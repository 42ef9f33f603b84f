// The `aviary` command table. Each command declares its options once in an
// OptionRegistry (flags, --config keys, effective options and docs all come from it),
// checks them, and calls a library function with typed arguments. Main() catches
// InputError once: one message on stderr, exit status 2, nothing half-written (every
// output goes through AtomicFile).
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "aviary/util/options.h"

namespace aviary::cli {

class Command {
 public:
  virtual ~Command() = default;
  // Declares the command's options (fields of the command object).
  virtual void Register(OptionRegistry& registry) = 0;
  // Runs after the options were finalized. Commands that write outputs also write
  // `registry.WriteEffective(...)` beside them.
  virtual void Run(const OptionRegistry& registry) = 0;
};

struct CommandSpec {
  std::string path;     // words after `aviary`, e.g. "calib convert"
  std::string summary;  // one line for `aviary --help`
  std::function<std::unique_ptr<Command>()> make;
};

template <typename T>
CommandSpec Spec(std::string path, std::string summary) {
  return {std::move(path), std::move(summary), [] { return std::make_unique<T>(); }};
}

// Whether two paths name the same file (an output that would overwrite an input).
bool SameFile(const std::filesystem::path& a, const std::filesystem::path& b);

// The names of a comma-separated list given to `flag` (none for an empty text); InputError
// "FLAG TEXT: an empty name in the list" for two commas in a row or one at either end.
std::vector<std::string> CommaList(const std::string& flag, const std::string& text);

// Every command, in the order `aviary --help` lists them: the groups below, concatenated.
const std::vector<CommandSpec>& Commands();

// Command groups, each defined in its own <group>_commands.cc.
std::vector<CommandSpec> CoreCommands();  // calib, recording, options (cli.cc)
std::vector<CommandSpec> SimCommands();   // simulate (sim_commands.cc)
std::vector<CommandSpec> DetectCommands();  // detect, eval detections (detect_commands.cc)
std::vector<CommandSpec> ReconstructCommands();  // reconstruct (reconstruct_commands.cc)
std::vector<CommandSpec> EvalCommands();  // eval mot, eval candidates (eval_commands.cc)
std::vector<CommandSpec> TrackCommands();  // track (track_commands.cc)
std::vector<CommandSpec> TrainCommands();  // detect train (train_commands.cc)
std::vector<CommandSpec> SocialCommands();  // social analyze (social_commands.cc)
std::vector<CommandSpec> WildCommands();  // wild info, eval, show, stats (wild_commands.cc)
std::vector<CommandSpec> PipelineCommands();  // run, wild benchmark (pipeline_commands.cc)

// The whole CLI: returns the process exit status (0 success, 1 internal error, 2 bad input
// or usage).
int Main(int argc, char** argv);

}  // namespace aviary::cli
