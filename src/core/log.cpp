#include "handsight/core/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

#include "handsight/core/error.hpp"

namespace handsight {

void init_logging(const std::string& level) {
  auto lv = spdlog::level::from_str(level);
  if (lv == spdlog::level::off && level != "off")
    throw InputError("unknown log level '" + level + "' (use trace, debug, info, warn, error, off)");
  auto logger = spdlog::stderr_color_mt("handsight");
  logger->set_pattern("%H:%M:%S.%e %^%l%$ %v");
  spdlog::set_default_logger(logger);
  spdlog::set_level(lv);
}

}  // namespace handsight
