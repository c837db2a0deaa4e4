#pragma once
#include <nlohmann/json.hpp>

#include "handsight/eval/entries.hpp"

namespace handsight {
/// `handsight bench glove`: per-frame path vs appendix-A reference vs OpenCV chain on the same
/// sim:glove frames, plus the 100,000-entry library query.
nlohmann::json bench_glove(const RunOptions& opt);
}  // namespace handsight
