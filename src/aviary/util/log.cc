#include "aviary/util/log.h"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

namespace aviary {

void SetUpLogging(LogLevel level) {
  spdlog::drop("aviary");
  auto logger = spdlog::stderr_color_mt("aviary");
  logger->set_pattern("%^[%L]%$ %v");
  switch (level) {
    case LogLevel::kQuiet:
      logger->set_level(spdlog::level::warn);
      break;
    case LogLevel::kNormal:
      logger->set_level(spdlog::level::info);
      break;
    case LogLevel::kVerbose:
      logger->set_level(spdlog::level::debug);
      break;
  }
  spdlog::set_default_logger(logger);
}

}  // namespace aviary
