#include "handsight/core/options.hpp"

#include <algorithm>
#include <set>

namespace handsight {

nlohmann::json OptionInfo::to_json() const {
  return {{"key", key},   {"type", type}, {"default", value}, {"range", range},
          {"unit", unit}, {"doc", doc},   {"owner", owner}, {"live", live}};
}

std::string format_option_table(const std::vector<OptionInfo>& rows) {
  size_t wk = 3, wt = 4, wv = 7, wr = 5;
  for (const auto& r : rows)
    wk = std::max(wk, r.key.size()), wt = std::max(wt, r.type.size()), wv = std::max(wv, r.value.size()),
    wr = std::max(wr, r.range.size());
  std::string out =
      fmt::format("{:<{}}  {:<{}}  {:<{}}  {:<{}}  {}\n", "key", wk, "type", wt, "default", wv, "range", wr, "meaning");
  for (const auto& r : rows)
    out += fmt::format("{:<{}}  {:<{}}  {:<{}}  {:<{}}  {}{}{}\n", r.key, wk, r.type, wt, r.value, wv, r.range, wr, r.doc,
                       r.unit.empty() ? "" : " (" + r.unit + ")", r.live ? " [live]" : "");
  return out;
}

nlohmann::json option_table_json(const std::vector<OptionInfo>& rows) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& r : rows) a.push_back(r.to_json());
  return a;
}

namespace {
/// Levenshtein distance, for "did you mean".
size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}
}  // namespace

void check_known_keys(const Config& config, const std::vector<OptionInfo>& rows, const std::string& who) {
  std::set<std::string> known;
  for (const auto& r : rows) known.insert(r.key);
  for (const auto& k : config.keys()) {
    if (known.count(k)) continue;
    std::string nearest;
    size_t best = 4;  // suggest only close spellings
    for (const auto& r : rows)
      if (const size_t d = edit_distance(k, r.key); d < best) best = d, nearest = r.key;
    throw InputError(who + ": unknown option '" + k + "'" +
                     (nearest.empty() ? "" : " (did you mean '" + nearest + "'?)") + "; `handsight run " + who +
                     " --help-config` lists them");
  }
}

}  // namespace handsight
