#pragma once
// `handsight eval glove`: the app's per-frame path and the seed's own matcher (appendix B,
// literally) on the same sim:glove frames, scored against the simulator's truth.
#include <nlohmann/json.hpp>

#include "handsight/eval/entries.hpp"

namespace handsight {

/// Keys: top1_accuracy, position_error_px (median), rotation_accuracy, seed_top1_accuracy,
/// seed_position_error_px, frames, frames_scored, confusions, source, library, ...
/// --set keys are the glove app's config keys (palette, library, min_area, ...).
nlohmann::json run_glove_eval(const RunOptions& opt);

}  // namespace handsight
