#pragma once
// Evaluation and bench of the board app (seed 002).
#include <nlohmann/json.hpp>

#include "handsight/eval/board.hpp"
#include "handsight/eval/entries.hpp"

namespace handsight {

/// `eval board --dataset DIR`: hand-detected rate, ten-digit accuracy and confusion matrix of
/// the default and the seed model on labelled photos (--set fold=K: only the people of fold K).
/// `eval board --source sim:board[?variant=mono|stereo|ir]`: skin error, cursor error, clicks,
/// stereo distance error, IR detection.
nlohmann::json run_board_eval(const RunOptions& opt);
/// `bench board`: ms per frame at 320x240 .. 1280x960, mono and stereo, ours and the seed's.
nlohmann::json bench_board(const RunOptions& opt);


}  // namespace handsight
