#pragma once
// The board's demo path (src/eval/board_eval.cpp).
#include <string>
#include <vector>

#include "handsight/eval/app_eval.hpp"

namespace handsight {

/// `handsight demo`'s board: for each mode (mono, stereo, ir) the corners calibrated on
/// sim:board into OUT/<mode>/corners.yml, the app run with them (the X pointer too when $DISPLAY
/// is set), and the mode's `eval board --source` figures as report notes.
std::vector<AppRunResult> run_board_demo(const AppSpec& spec, int64_t frames, const std::string& out_dir,
                                         bool progress);

}  // namespace handsight
