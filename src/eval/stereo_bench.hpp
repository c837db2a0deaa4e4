#pragma once
// Pieces the stereo apps' benches share (desk, mocap): timing a tracker over stereo pairs, the
// stages' clocks as JSON.
#include <chrono>
#include <vector>

#include <nlohmann/json.hpp>

#include "handsight/core/frame.hpp"
#include "handsight/core/stage.hpp"

namespace handsight {

/// Calls tracker.process(left, right, t) over `pairs` twice — the first pass warms caches and
/// allocations, the second (its timestamps a second later, so filters see time go on) is timed —
/// and returns the second pass's ms per pair.
template <class Tracker>
std::vector<double> time_stereo_pairs(Tracker& tracker, const std::vector<Frame>& pairs) {
  std::vector<double> ms;
  for (int rep = 0; rep < 2; ++rep)
    for (const auto& p : pairs) {
      const auto a = std::chrono::steady_clock::now();
      tracker.process(p.color, p.right, p.timestamp + rep * 1000.0);
      if (rep == 1)
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
    }
  return ms;
}

/// {NAME: {median, p90, calls}} from the stages' own clocks.
nlohmann::json stage_times_json(const std::vector<const Stage*>& stages);

}  // namespace handsight
