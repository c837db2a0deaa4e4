// The one list of evaluations behind `handsight eval NAME`. Each module adds its entry.
#include "handsight/core/registry.hpp"

namespace handsight {

const std::vector<RunEntry>& eval_entries() {
  static const std::vector<RunEntry> entries = {
  };
  return entries;
}

}  // namespace handsight
