// The one list of evaluations behind `handsight eval NAME`. Each module adds its entry.
// Evaluations live beside the benches because some run a seed's reference algorithm side
// by side (reference/ is never linked into libhandsight).
#include "desk_eval.hpp"
#include "disparity_eval.hpp"
#include "glove_eval.hpp"
#include "handsight/eval/entries.hpp"
#include "handsight/eval/gestures.hpp"
#include "mocap_eval.hpp"

namespace handsight {

const std::vector<RunEntry>& eval_entries() {
  static const std::vector<RunEntry> entries = {
      {"glove", "glove pose top-1 / hand position error on sim:glove (drift + clutter), ours vs the seed's matcher",
       run_glove_eval},
      {"desk", "desk Table 1 (5 targets, screen px and plane mm), touch precision/recall, press latency on sim:desk",
       run_desk_eval},
      {"mocap",
       "mocap 3-D head/hand error, labels, IK and distance error on sim:mocap at 1.15-2.5 m; on a mono video the "
       "region-limited face labels against the full-frame detector",
       run_mocap_eval},
      {"disparity", "disparity bad-1/bad-2/density/ms on Middlebury Aloe: default vs StereoBM/StereoSGBM defaults",
       geometry::eval_disparity},
      {"gestures",
       "gestures: the seed's NTU protocol on sim:depth (train variations 1-6, test 7-10; Table I's four and all ten, "
       "ours vs the seed's model), or --dataset DIR --model DB on a labelled folder",
       run_gestures_eval,
       {{"protocol", "protocol", "the seed's protocol on --source (ntu)"},
        {"dataset", "dataset", "a labelled folder DIR/<label>/<image> to score instead"},
        {"model", "model_db", "the database of 'handsight gestures train' (with --dataset)"}}},
  };
  return entries;
}

}  // namespace handsight
