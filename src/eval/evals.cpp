// The one list of evaluations behind `handsight eval NAME`. Each module adds its entry.
// Evaluations live beside the benches because some run a seed's reference algorithm side
// by side (reference/ is never linked into libhandsight).
#include "board_eval.hpp"
#include "desk_eval.hpp"
#include "disparity_eval.hpp"
#include "glove_eval.hpp"
#include "handsight/eval/entries.hpp"
#include "mocap_eval.hpp"

namespace handsight {

const std::vector<RunEntry>& eval_entries() {
  static const std::vector<RunEntry> entries = {
      {"glove", "glove pose top-1 / hand position error on sim:glove (drift + clutter), ours vs the seed's matcher",
       run_glove_eval},
      {"board",
       "board: --dataset DIR (hand detected, ten-digit accuracy, confusion; default vs seed model) or --source "
       "sim:board[?variant=mono|stereo|ir] (skin error, cursor error, clicks, distance error, IR detection)",
       run_board_eval},
      {"desk", "desk Table 1 (5 targets, screen px and plane mm), touch precision/recall, press latency on sim:desk",
       run_desk_eval},
      {"mocap",
       "mocap 3-D head/hand error, labels, IK and distance error on sim:mocap at 1.15-2.5 m; on a mono video the "
       "region-limited face labels against the full-frame detector",
       run_mocap_eval},
      {"disparity", "disparity bad-1/bad-2/density/ms on Middlebury Aloe: default vs StereoBM/StereoSGBM defaults",
       geometry::eval_disparity},
  };
  return entries;
}

}  // namespace handsight
