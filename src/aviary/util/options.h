// One declaration per option. A command's options are registered once (TOML key, field,
// help, command-line name); from that single list come the command-line flags, the values
// read from a `--config` TOML file, the effective options written beside every output, and
// the reference tables in docs/ (`aviary options --markdown`). Flags given on the command
// line win over the config file, which wins over the defaults in the *Options structs.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <variant>
#include <deque>
#include <vector>

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace aviary {

class OptionRegistry {
 public:
  using FieldPtr = std::variant<bool*, int*, long*, double*, std::string*,
                                std::filesystem::path*, std::vector<double>*>;

  struct Entry {
    std::string key;       // TOML key, dotted for tables: "render.width"
    std::string cli_name;  // "--width", or a name without dashes for a positional argument
    std::string help;
    FieldPtr field;
    std::string default_text;  // the value before parsing, as text
    bool required = false;
    bool in_effective = true;  // written in the effective options (false: e.g. --config)
    CLI::Option* cli_option = nullptr;
    bool set = false;  // given on the command line or in the config file
  };

  explicit OptionRegistry(std::string command);

  // Registers `field` (whose current value is the default). `cli_name` defaults to
  // "--" + key with '.' and '_' turned into '-'. Returns the entry for further settings.
  template <typename T>
  Entry& Add(std::string key, T* field, std::string help, std::string cli_name = "") {
    return AddEntry(std::move(key), FieldPtr(field), std::move(help), std::move(cli_name));
  }
  Entry& Required(Entry& entry) {
    entry.required = true;
    return entry;
  }

  // Adds every entry as an option of `app`, plus `--config FILE`.
  void BindToCli(CLI::App& app);

  // After the command line was parsed: reads the config file (if one was given), sets every
  // entry that the command line did not, checks required entries. Throws InputError naming
  // the file and key for unknown keys, wrong types, or missing required values.
  void Finalize();

  // Reads a config file directly (tests; commands use --config through Finalize()).
  void ApplyConfigFile(const std::filesystem::path& path);

  // The effective options as TOML text, with the command name and Aviary's version.
  std::string EffectiveToml() const;

  // Writes EffectiveToml() atomically to `path`.
  void WriteEffective(const std::filesystem::path& path) const;

  // A Markdown table of the options: flag, key, default, help.
  std::string ToMarkdown() const;

  const std::deque<Entry>& entries() const { return entries_; }
  const std::string& command() const { return command_; }
  const std::filesystem::path& config_path() const { return config_path_; }

 private:
  Entry& AddEntry(std::string key, FieldPtr field, std::string help, std::string cli_name);

  std::string command_;
  std::deque<Entry> entries_;  // deque: references from Add() stay valid
  std::filesystem::path config_path_;
  CLI::Option* config_option_ = nullptr;
};

// Effective-options path for an output: "<dir>/options.toml" for a directory output,
// "<file>.options.toml" for a single-file output.
std::filesystem::path EffectiveOptionsPathFor(const std::filesystem::path& output,
                                              bool output_is_directory);

}  // namespace aviary
