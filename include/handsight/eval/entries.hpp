#pragma once
// Evaluations (`handsight eval NAME`) and side-by-side benchmarks (`handsight bench NAME`):
// one option set and one result shape (a JSON object written with --json OUT). Each bench
// runs Handsight's path, the seed's reference algorithm and the plain OpenCV way on the same
// frames in the same run; each evaluation scores against simulator truth or a data set.
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace handsight {

struct RunOptions {
  std::string source;                      ///< --source (empty = the entry's default)
  int64_t frames = -1;                     ///< --frames (-1 = the entry's default)
  uint64_t seed = 1;                       ///< --seed
  std::string out_dir;                     ///< --out: folder for pictures / extra files (may be empty)
  std::map<std::string, std::string> set;  ///< --set KEY=VALUE
  std::string seeds;                       ///< --seeds A-B or a,b,c (eval entries that take many streams)
  int jobs = 1;                            ///< --jobs: streams run at once (with --seeds)
  bool progress = true;
  std::string get(const std::string& k, const std::string& fallback) const {
    auto it = set.find(k);
    return it == set.end() ? fallback : it->second;
  }
};

struct RunEntry {
  std::string name;
  std::string summary;
  /// Returns the result object; throws Error on bad input.
  std::function<nlohmann::json(const RunOptions&)> run;
  /// Extra flags of this entry: --FLAG VALUE lands in RunOptions::set[key].
  struct Flag {
    std::string flag, key, doc;
  };
  std::vector<Flag> flags = {};
  /// The entry runs one stream per seed of --seeds and pools them (else --seeds is refused).
  bool takes_seeds = false;
};

/// Parses --seeds: ranges and lists, "1-40", "2,4,9", "1-5,9" (each seed once, in the order
/// given). Throws InputError naming the bad part (empty, not a number, A > B, over 10,000 seeds).
std::vector<uint64_t> parse_seed_list(const std::string& text);

/// `handsight eval NAME` entries (src/eval/evals.cpp lists them).
const std::vector<RunEntry>& eval_entries();

/// `handsight bench NAME` entries (src/eval/harness.cpp lists them).
const std::vector<RunEntry>& bench_entries();

/// Times `fn` `reps` times after `warmup` untimed calls; returns {median, p90} in ms.
nlohmann::json time_ms(int warmup, int reps, const std::function<void()>& fn);

}  // namespace handsight
