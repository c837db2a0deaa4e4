#pragma once
// `handsight eval desk` and `handsight bench desk` (seed 003).
#include <nlohmann/json.hpp>

#include "handsight/eval/entries.hpp"

namespace handsight {

/// Screen calibrated by the circle path on sim:desk?circles=1, then the app's tracker on
/// sim:desk scored against the truth: Table-1 per target (mean/std screen error px, plane
/// distance error mm), touch precision/recall over the taps, press latency in frames.
/// Keys: targets, touch_precision, touch_recall, press_latency_frames, calibration_residual_px, ...
nlohmann::json run_desk_eval(const RunOptions& opt);

/// ms per stereo pair (one thread) per stage; the O(n) fingertip pass against the direct O(n·s)
/// formula on a 2,000-code contour. Keys: ms_per_pair, stages, fingertip_ms_2000,
/// fingertip_direct_ms_2000.
nlohmann::json bench_desk(const RunOptions& opt);

}  // namespace handsight
