// Reading a TOML file whose syntax errors name the file and line (toml++ throws a
// parse_error that knows the line but not which of our files it came from).
#pragma once

#include <filesystem>

#include <toml++/toml.h>

namespace aviary {

// The parsed file; InputError "PATH:LINE:COLUMN: invalid TOML: what is wrong" when it is not
// valid TOML (a missing file is ReadTextFile's error: callers that name what the file is
// check first).
toml::table ReadTomlFile(const std::filesystem::path& path);

}  // namespace aviary
