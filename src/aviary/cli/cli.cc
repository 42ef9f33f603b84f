#include <algorithm>
#include <iostream>
#include <map>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "aviary/calib/calibration_io.h"
#include "aviary/cli/calib_commands.h"
#include "aviary/cli/command.h"
#include "aviary/io/recording.h"
#include "aviary/util/error.h"
#include "aviary/util/log.h"
#include "aviary/util/version.h"

namespace aviary::cli {
namespace {

namespace fs = std::filesystem;

std::optional<CalibrationFormat> FormatOrAuto(const std::string& name) {
  if (name.empty() || name == "auto") return std::nullopt;
  return ParseCalibrationFormat(name);
}

class CalibConvert : public Command {
 public:
  void Register(OptionRegistry& r) override {
    r.Required(r.Add("in", &in_, "calibration to read (.toml anipose, .yaml/.yml Kalibr or OpenCV)"));
    r.Required(r.Add("out", &out_, "calibration to write (format from the extension, see --to)"));
    r.Add("from", &from_, "input format: anipose, kalibr, opencv (empty: from the file)");
    r.Add("to", &to_,
          "output format: anipose, kalibr, opencv (empty: .toml anipose; .yaml/.yml OpenCV, "
          "Kalibr when the name contains 'camchain')");
  }
  void Run(const OptionRegistry& r) override {
    CalibConvertOptions options{in_, out_, FormatOrAuto(from_), FormatOrAuto(to_)};
    const CalibConvertResult result = ConvertCalibration(options);
    r.WriteEffective(EffectiveOptionsPathFor(out_, false));
    fmt::print("wrote {} ({} cameras, {} -> {}); read back, it projects within {:.2g} px of {}\n",
               out_.string(), result.cameras, ToString(result.from), ToString(result.to),
               result.max_round_trip_px, in_.string());
  }

 private:
  fs::path in_, out_;
  std::string from_, to_;
};

class CalibCheck : public Command {
 public:
  void Register(OptionRegistry& r) override {
    r.Required(r.Add("calibration", &calibration_, "calibration file to check", "calibration"));
    r.Add("recording", &recording_,
          "recording directory: check that every camera has a video of its calibrated size");
    r.Add("max_depth", &options_.summary.max_depth,
          "farthest depth (m) at which view overlap is sampled; 0: twice the rig's extent");
  }
  void Run(const OptionRegistry&) override {
    options_.calibration = calibration_;
    if (!recording_.empty()) options_.recording = recording_;
    if (!(options_.summary.max_depth >= 0)) {
      ThrowInput("calib check: --max-depth must be >= 0 (got {})", options_.summary.max_depth);
    }
    const CalibCheckResult result = CheckCalibration(options_);
    fmt::print("{}", result.text);
    for (const auto& warning : result.warnings) spdlog::warn("{}", warning);
  }

 private:
  fs::path calibration_, recording_;
  CalibCheckOptions options_;
};

class CalibExample : public Command {
 public:
  void Register(OptionRegistry& r) override {
    r.Required(r.Add("out", &out_, "calibration file to write (.toml, .yaml, camchain .yaml)"));
    r.Add("width", &rig_.width, "image width, pixels");
    r.Add("height", &rig_.height, "image height, pixels");
    r.Add("horizontal_fov_deg", &rig_.horizontal_fov_deg, "horizontal field of view, degrees",
          "--hfov");
  }
  void Run(const OptionRegistry& r) override {
    if (rig_.width < 16 || rig_.height < 16 || rig_.width > 16384 || rig_.height > 16384) {
      ThrowInput("calib example: image size {}x{} is outside 16..16384 pixels", rig_.width,
                 rig_.height);
    }
    if (!(rig_.horizontal_fov_deg > 1 && rig_.horizontal_fov_deg < 170)) {
      ThrowInput("calib example: --hfov {} is outside (1, 170) degrees", rig_.horizontal_fov_deg);
    }
    WriteExampleCalibration(rig_, out_);
    r.WriteEffective(EffectiveOptionsPathFor(out_, false));
    fmt::print("wrote {}: the reference aviary's 8 cameras (6 x 2.4 x 2.4 m, {}x{}, {} deg)\n",
               out_.string(), rig_.width, rig_.height, rig_.horizontal_fov_deg);
  }

 private:
  fs::path out_;
  BoxRigOptions rig_;
};

class RecordingInfo : public Command {
 public:
  void Register(OptionRegistry& r) override {
    r.Required(r.Add("recording", &dir_, "recording directory", "recording"));
  }
  void Run(const OptionRegistry&) override {
    const Recording recording = Recording::Open(dir_);
    fmt::print("{}: {} cameras, {} frames in common, {:.4g} Hz{}\n", dir_.string(),
               recording.cameras().size(), recording.common_frame_count(), recording.fps(),
               recording.calibration() ? ", calibration " + recording.calibration()->string()
                                       : "");
    for (const auto& c : recording.cameras()) {
      fmt::print("  {:<10} {}x{} {:>8} frames {:>7.3g} Hz  {}{}\n", c.name, c.width, c.height,
                 c.frame_count, c.fps, c.video.string(),
                 c.timestamps_file ? "  timestamps " + c.timestamps_file->string() : "");
    }
  }

 private:
  fs::path dir_;
};

class OptionsDoc : public Command {
 public:
  void Register(OptionRegistry& r) override {
    r.Add("markdown", &markdown_, "print every command's options as Markdown tables");
  }
  void Run(const OptionRegistry&) override {
    for (const auto& spec : Commands()) {
      if (spec.path == "options") continue;
      OptionRegistry registry(spec.path);
      auto command = spec.make();
      command->Register(registry);
      if (markdown_) {
        fmt::print("### `aviary {}`\n\n{}\n\n{}\n", spec.path, spec.summary,
                   registry.ToMarkdown());
      } else {
        fmt::print("aviary {}\n", spec.path);
        for (const auto& e : registry.entries()) {
          fmt::print("  {:<22} {:<24} {}\n", e.cli_name, e.key,
                     e.required ? "(required)" : "default " + e.default_text);
        }
      }
    }
  }

 private:
  bool markdown_ = false;
};

}  // namespace

std::vector<CommandSpec> CoreCommands() {
  return {
      Spec<CalibConvert>("calib convert", "convert a calibration between anipose, Kalibr, OpenCV"),
      Spec<CalibCheck>("calib check",
                       "print a rig's cameras and view overlaps; check it against a recording"),
      Spec<CalibExample>("calib example", "write the reference aviary's 8-camera calibration"),
      Spec<RecordingInfo>("recording info", "list a recording's videos, sizes and frame counts"),
      Spec<OptionsDoc>("options", "list every command's options (--markdown for docs/cli.md)"),
  };
}

bool SameFile(const std::filesystem::path& a, const std::filesystem::path& b) {
  std::error_code error;
  return std::filesystem::weakly_canonical(a, error) == std::filesystem::weakly_canonical(b, error);
}

std::vector<std::string> CommaList(const std::string& flag, const std::string& text) {
  std::vector<std::string> list;
  for (std::size_t begin = 0; !text.empty() && begin <= text.size();) {
    const std::size_t end = std::min(text.find(',', begin), text.size());
    if (end == begin) ThrowInput("{} {}: an empty name in the list", flag, text);
    list.push_back(text.substr(begin, end - begin));
    begin = end + 1;
  }
  return list;
}

const std::vector<CommandSpec>& Commands() {
  static const std::vector<CommandSpec> commands = [] {
    std::vector<CommandSpec> all;
    // One line per command group; each group lives in its own <group>_commands.cc.
    for (auto group : {CoreCommands, SimCommands, DetectCommands, TrainCommands,
                       ReconstructCommands, TrackCommands, WildCommands, EvalCommands,
                       SocialCommands, PipelineCommands}) {
      for (auto& spec : group()) all.push_back(std::move(spec));
    }
    return all;
  }();
  return commands;
}

int Main(int argc, char** argv) {
  CLI::App app{"Aviary: 3D tracking, identities and social networks of animal groups from "
               "synchronized multi-camera video. 'aviary <command> --help' for each command."};
  app.set_version_flag("--version", std::string("aviary ") + kVersion);
  app.require_subcommand(1);
  bool verbose = false, quiet = false;
  app.add_flag("-v,--verbose", verbose, "more log output")->trigger_on_parse();
  app.add_flag("-q,--quiet", quiet, "only warnings and errors")->trigger_on_parse();

  struct Bound {
    const CommandSpec* spec;
    CLI::App* app;
    std::unique_ptr<Command> command;
    std::unique_ptr<OptionRegistry> registry;
  };
  std::vector<Bound> bound;
  std::map<std::string, CLI::App*> groups, leaves;
  for (const auto& spec : Commands()) {
    CLI::App* parent = &app;
    const auto space = spec.path.find(' ');
    std::string leaf = spec.path;
    if (space != std::string::npos) {
      const std::string group = spec.path.substr(0, space);
      leaf = spec.path.substr(space + 1);
      auto it = groups.find(group);
      const auto leaf_command = leaves.find(group);
      if (leaf_command != leaves.end()) {
        // A command that also has subcommands ("detect" and "detect train"): they hang off
        // the command itself, which keeps its own options and summary.
        parent = leaf_command->second;
      } else if (it == groups.end()) {
        CLI::App* g = app.add_subcommand(group, "'aviary " + group + " --help' lists them");
        g->require_subcommand(1);
        it = groups.emplace(group, g).first;
      }
      if (leaf_command == leaves.end()) parent = it->second;
    }
    Bound b{&spec, parent->add_subcommand(leaf, spec.summary), spec.make(),
            std::make_unique<OptionRegistry>(spec.path)};
    b.command->Register(*b.registry);
    b.registry->BindToCli(*b.app);
    if (parent == &app) leaves.emplace(spec.path, b.app);
    bound.push_back(std::move(b));
  }
  for (auto& [name, group] : groups) {
    std::string list;
    for (const auto& b : bound) {
      if (b.spec->path.rfind(name + " ", 0) == 0) list += (list.empty() ? "" : ", ") + b.app->get_name();
    }
    group->description("commands: " + list);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  SetUpLogging(quiet ? LogLevel::kQuiet : verbose ? LogLevel::kVerbose : LogLevel::kNormal);

  // The deepest parsed command runs: "detect train" parses "detect" too.
  std::stable_sort(bound.begin(), bound.end(), [](const Bound& a, const Bound& b) {
    return a.spec->path.size() > b.spec->path.size();
  });
  for (auto& b : bound) {
    if (!b.app->parsed()) continue;
    try {
      b.registry->Finalize();
      b.command->Run(*b.registry);
      return 0;
    } catch (const InputError& e) {
      std::cerr << "aviary " << b.spec->path << ": error: " << e.what() << "\n";
      return 2;
    } catch (const std::exception& e) {
      std::cerr << "aviary " << b.spec->path
                << ": internal error (a bug in Aviary; please report it with the command line): "
                << e.what() << "\n";
      return 1;
    }
  }
  std::cerr << "aviary: no command given; 'aviary --help' lists them\n";
  return 2;
}

}  // namespace aviary::cli
