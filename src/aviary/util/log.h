// Logging set-up: spdlog to stderr, one format for every command. Library code logs through
// spdlog's default logger; the CLI sets the level from --verbose / --quiet.
#pragma once

namespace aviary {

enum class LogLevel { kQuiet, kNormal, kVerbose };

void SetUpLogging(LogLevel level);

}  // namespace aviary
