#include "aviary/util/toml_file.h"

#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"

namespace aviary {

toml::table ReadTomlFile(const std::filesystem::path& path) {
  try {
    return toml::parse(ReadTextFile(path), path.string());
  } catch (const toml::parse_error& e) {
    ThrowInput("{}:{}:{}: invalid TOML: {}", path.string(), e.source().begin.line,
               e.source().begin.column, e.description());
  }
}

}  // namespace aviary
