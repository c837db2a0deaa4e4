#include "handsight/core/stage.hpp"

#include <algorithm>

#include "handsight/core/stats.hpp"

namespace handsight {

double StageClock::quantile_ms(double q) const {
  const size_t n = static_cast<size_t>(std::min<int64_t>(calls_, static_cast<int64_t>(kWindow)));
  if (n == 0) return 0;
  return quantile(std::vector<double>(window_.begin(), window_.begin() + static_cast<std::ptrdiff_t>(n)), q);
}

std::vector<StageTime> stage_times(const std::vector<const Stage*>& stages) {
  std::vector<StageTime> out;
  for (const Stage* s : stages)
    out.push_back({s->name(), s->clock().calls(), s->clock().median_ms(), s->clock().quantile_ms(0.9)});
  return out;
}

}  // namespace handsight
