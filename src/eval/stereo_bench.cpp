#include "stereo_bench.hpp"

namespace handsight {

nlohmann::json stage_times_json(const std::vector<const Stage*>& stages) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& s : stage_times(stages))
    out[s.name] = {{"median", s.median_ms}, {"p90", s.p90_ms}, {"calls", s.calls}};
  return out;
}

}  // namespace handsight
