// The direction-cancellation vector by its defining sum, position by position (seed 003 §4.2).
#include "desk_dcv_direct.hpp"

#include <cstdlib>

namespace handsight::reference {

void dcv_direct(const std::vector<uint8_t>& codes, int s, std::vector<Dcv>& out) {
  const auto n = static_cast<int64_t>(codes.size());
  out.assign(codes.size(), Dcv{0, 0, 0, 0});
  for (int64_t i = 0; i < n; ++i) {
    Dcv& v = out[static_cast<size_t>(i)];
    for (int64_t k = i - s; k <= i + s; ++k) {
      const int c = codes[static_cast<size_t>(((k % n) + n) % n)];
      const int group = c % 4;                    // g(c): 0/4 -> 0, 1/5 -> 1, ...
      v[group] += (c - group) / 4 == 0 ? 1 : -1;  // one direction +1, its opposite -1
    }
  }
}

int fingertip_direct(const std::vector<uint8_t>& codes, const FingertipCriteria& c, std::vector<Dcv>& scratch) {
  dcv_direct(codes, c.s, scratch);
  int best = -1, best_norm = 1 << 30;
  for (size_t i = 0; i < scratch.size(); ++i) {
    int l1 = 0;
    bool ok = true;
    for (int j = 0; j < 4; ++j) {
      ok = ok && std::abs(scratch[i][j]) <= c.max_component;
      l1 += std::abs(scratch[i][j]);
    }
    if (ok && l1 <= c.max_norm && l1 < best_norm) best = static_cast<int>(i), best_norm = l1;
  }
  return best;
}

}  // namespace handsight::reference
