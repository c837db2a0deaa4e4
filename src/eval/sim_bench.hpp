#pragma once
// `handsight bench sim`: render rate of every simulator scene at 640x480 on one thread.
#include <nlohmann/json.hpp>

#include "handsight/eval/entries.hpp"

namespace handsight {

nlohmann::json bench_sim(const RunOptions& options);

}  // namespace handsight
