#pragma once
// Structured logging through spdlog. Messages go to stderr so stdout can carry events.
#include <spdlog/spdlog.h>

namespace handsight {
/// Level from "trace|debug|info|warn|error|off"; throws InputError otherwise.
void init_logging(const std::string& level);
}  // namespace handsight
