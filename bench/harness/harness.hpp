#pragma once
// Side-by-side benchmarks behind `handsight bench NAME`: each runs Handsight's path, the
// seed's reference algorithm and the plain OpenCV way on the same frames in the same run.
#include "handsight/core/registry.hpp"

namespace handsight {

/// `handsight eval NAME` entries (bench/harness/evals.cpp lists them).
const std::vector<RunEntry>& eval_entries();

/// `handsight bench NAME` entries (bench/harness/harness.cpp lists them).
const std::vector<RunEntry>& bench_entries();

/// Times `fn` `reps` times after `warmup` untimed calls; returns {median, p90} in ms.
nlohmann::json time_ms(int warmup, int reps, const std::function<void()>& fn);

}  // namespace handsight
