#include "aviary/util/options.h"

#include <CLI/CLI.hpp>
#include <sstream>
#include <toml++/toml.h>

#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"
#include "aviary/util/toml_file.h"
#include "aviary/util/version.h"

namespace aviary {
namespace {

std::string DefaultCliName(const std::string& key) {
  std::string name = "--" + key;
  for (char& c : name) {
    if (c == '.' || c == '_') c = '-';
  }
  return name;
}

std::string FormatDouble(double v) { return fmt::format("{}", v); }

std::string ValueText(const OptionRegistry::FieldPtr& field) {
  return std::visit(
      [](auto* p) -> std::string {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, bool>) {
          return *p ? "true" : "false";
        } else if constexpr (std::is_same_v<T, double>) {
          return FormatDouble(*p);
        } else if constexpr (std::is_same_v<T, std::string>) {
          return *p;
        } else if constexpr (std::is_same_v<T, std::filesystem::path>) {
          return p->string();
        } else if constexpr (std::is_same_v<T, std::vector<double>>) {
          std::string text;
          for (std::size_t i = 0; i < p->size(); ++i) {
            text += (i ? "," : "") + FormatDouble((*p)[i]);
          }
          return text;
        } else {
          return std::to_string(*p);
        }
      },
      field);
}

const char* TypeName(const OptionRegistry::FieldPtr& field) {
  return std::visit(
      [](auto* p) -> const char* {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, bool>) return "a boolean";
        if constexpr (std::is_same_v<T, int> || std::is_same_v<T, long>) return "an integer";
        if constexpr (std::is_same_v<T, double>) return "a number";
        if constexpr (std::is_same_v<T, std::vector<double>>) return "an array of numbers";
        return "a string";
      },
      field);
}

// Sets `field` from a TOML node; returns false if the node has the wrong type.
bool SetFromToml(const OptionRegistry::FieldPtr& field, const toml::node& node) {
  return std::visit(
      [&node](auto* p) -> bool {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, bool>) {
          if (auto v = node.value_exact<bool>()) return (*p = *v, true);
          return false;
        } else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, long>) {
          auto v = node.value_exact<int64_t>();
          if (!v || *v < std::numeric_limits<T>::min() || *v > std::numeric_limits<T>::max()) {
            return false;
          }
          *p = static_cast<T>(*v);
          return true;
        } else if constexpr (std::is_same_v<T, double>) {
          if (!node.is_number()) return false;
          *p = node.value<double>().value();
          return true;
        } else if constexpr (std::is_same_v<T, std::vector<double>>) {
          const auto* array = node.as_array();
          if (!array) return false;
          std::vector<double> values;
          for (const auto& element : *array) {
            if (!element.is_number()) return false;
            values.push_back(element.value<double>().value());
          }
          *p = std::move(values);
          return true;
        } else {
          if (auto v = node.value_exact<std::string>()) return (*p = *v, true);
          return false;
        }
      },
      field);
}

void InsertIntoToml(toml::table& root, const std::string& key, const OptionRegistry::FieldPtr& f) {
  toml::table* table = &root;
  std::string_view rest = key;
  for (auto dot = rest.find('.'); dot != std::string_view::npos; dot = rest.find('.')) {
    auto [it, inserted] = table->insert(rest.substr(0, dot), toml::table{});
    table = it->second.as_table();
    AVIARY_CHECK(table != nullptr);
    rest.remove_prefix(dot + 1);
  }
  std::visit(
      [&](auto* p) {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, std::filesystem::path>) {
          table->insert_or_assign(rest, p->string());
        } else if constexpr (std::is_same_v<T, std::vector<double>>) {
          toml::array array;
          for (double v : *p) array.push_back(v);
          table->insert_or_assign(rest, std::move(array));
        } else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, long>) {
          table->insert_or_assign(rest, static_cast<int64_t>(*p));
        } else {
          table->insert_or_assign(rest, *p);
        }
      },
      f);
}

// Collects the dotted keys of every value (not table) in `table`.
void CollectKeys(const toml::table& table, const std::string& prefix,
                 std::vector<std::string>& keys) {
  for (const auto& [key, node] : table) {
    std::string full = prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
    if (const auto* sub = node.as_table()) {
      CollectKeys(*sub, full, keys);
    } else {
      keys.push_back(full);
    }
  }
}

}  // namespace

OptionRegistry::OptionRegistry(std::string command) : command_(std::move(command)) {}

OptionRegistry::Entry& OptionRegistry::AddEntry(std::string key, FieldPtr field, std::string help,
                                                std::string cli_name) {
  for (const auto& entry : entries_) AVIARY_CHECK(entry.key != key);
  Entry entry;
  entry.cli_name = cli_name.empty() ? DefaultCliName(key) : std::move(cli_name);
  entry.key = std::move(key);
  entry.help = std::move(help);
  entry.field = field;
  entry.default_text = ValueText(field);
  entries_.push_back(std::move(entry));
  return entries_.back();
}

void OptionRegistry::BindToCli(CLI::App& app) {
  for (auto& entry : entries_) {
    std::string help = entry.help;
    if (!entry.default_text.empty() && !entry.required) help += " [default: " + entry.default_text + "]";
    std::visit(
        [&](auto* p) {
          using T = std::remove_pointer_t<decltype(p)>;
          if constexpr (std::is_same_v<T, bool>) {
            entry.cli_option = app.add_flag(entry.cli_name, *p, help);
          } else if constexpr (std::is_same_v<T, std::vector<double>>) {
            entry.cli_option = app.add_option(entry.cli_name, *p, help)->delimiter(',');
          } else {
            entry.cli_option = app.add_option(entry.cli_name, *p, help);
          }
        },
        entry.field);
  }
  config_option_ =
      app.add_option("--config", config_path_, "TOML file with option values (flags win over it)");
}

void OptionRegistry::ApplyConfigFile(const std::filesystem::path& path) {
  const toml::table table = ReadTomlFile(path);
  std::vector<std::string> keys;
  CollectKeys(table, "", keys);
  for (const auto& key : keys) {
    if (key == "command" || key == "aviary_version") continue;  // written by EffectiveToml()
    auto it = std::find_if(entries_.begin(), entries_.end(),
                           [&](const Entry& e) { return e.key == key; });
    if (it == entries_.end()) {
      std::string known;
      for (const auto& e : entries_) known += (known.empty() ? "" : ", ") + e.key;
      ThrowInput("{}: unknown option '{}' for 'aviary {}' (known: {})", path.string(), key,
                 command_, known);
    }
    if (it->cli_option != nullptr && it->cli_option->count() > 0) continue;  // flag wins
    const toml::node* node = table.at_path(key).node();
    AVIARY_CHECK(node != nullptr);
    if (!SetFromToml(it->field, *node)) {
      ThrowInput("{}:{}: option '{}' must be {}", path.string(), node->source().begin.line, key,
                 TypeName(it->field));
    }
    it->set = true;
  }
}

void OptionRegistry::Finalize() {
  for (auto& entry : entries_) {
    if (entry.cli_option != nullptr && entry.cli_option->count() > 0) entry.set = true;
  }
  if (!config_path_.empty()) ApplyConfigFile(config_path_);
  for (const auto& entry : entries_) {
    if (entry.required && !entry.set) {
      ThrowInput("aviary {}: {} is required (on the command line, or as '{}' in --config)",
                 command_, entry.cli_name, entry.key);
    }
  }
}

std::string OptionRegistry::EffectiveToml() const {
  toml::table root;
  root.insert("command", command_);
  root.insert("aviary_version", std::string(kVersion));
  for (const auto& entry : entries_) {
    if (entry.in_effective) InsertIntoToml(root, entry.key, entry.field);
  }
  std::ostringstream out;
  out << "# Effective options of 'aviary " << command_ << "'; usable as --config.\n";
  out << root << "\n";
  return out.str();
}

void OptionRegistry::WriteEffective(const std::filesystem::path& path) const {
  WriteFileAtomically(path, EffectiveToml());
}

std::string OptionRegistry::ToMarkdown() const {
  std::string md = "| flag | config key | default | meaning |\n|---|---|---|---|\n";
  for (const auto& entry : entries_) {
    std::string def = entry.required ? "(required)" : "`" + entry.default_text + "`";
    if (!entry.required && entry.default_text.empty()) def = "(none)";
    md += fmt::format("| `{}` | `{}` | {} | {} |\n", entry.cli_name, entry.key, def, entry.help);
  }
  return md;
}

std::filesystem::path EffectiveOptionsPathFor(const std::filesystem::path& output,
                                              bool output_is_directory) {
  if (output_is_directory) return output / "options.toml";
  std::filesystem::path path = output;
  path += ".options.toml";
  return path;
}

}  // namespace aviary
