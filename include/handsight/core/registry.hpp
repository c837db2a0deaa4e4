#pragma once
// Evaluations (`handsight eval NAME`) and side-by-side benchmarks (`handsight bench NAME`)
// share one option set and one result shape (a JSON object written with --json OUT).
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace handsight {

struct RunOptions {
  std::string source;           ///< --source (empty = the entry's default)
  int64_t frames = -1;          ///< --frames (-1 = the entry's default)
  uint64_t seed = 1;            ///< --seed
  std::string out_dir;          ///< --out: folder for pictures / extra files (may be empty)
  std::map<std::string, std::string> set;  ///< --set KEY=VALUE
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
};


}  // namespace handsight
