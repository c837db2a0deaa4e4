// The one list of evaluations behind `handsight eval NAME`. Each module adds its entry.
// Evaluations live beside the benches because some run a seed's reference algorithm side
// by side (reference/ is never linked into libhandsight).
#include "board_eval.hpp"
#include "desk_eval.hpp"
#include "disparity_eval.hpp"
#include "glove_eval.hpp"
#include "handsight/eval/entries.hpp"
#include "handsight/eval/gestures.hpp"
#include "mocap_eval.hpp"

#include <algorithm>
#include <charconv>
#include <set>

#include "handsight/core/error.hpp"

namespace handsight {

namespace {
uint64_t parse_seed(const std::string& text, const std::string& part) {
  uint64_t v = 0;
  const char* end = text.data() + text.size();
  const auto [p, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc() || p != end)
    throw InputError("--seeds: '" + part + "' is not a seed or a range A-B of seeds (whole numbers >= 0)");
  return v;
}
}  // namespace

std::vector<uint64_t> parse_seed_list(const std::string& text) {
  constexpr size_t kMaxSeeds = 10000;
  std::vector<uint64_t> out;
  std::set<uint64_t> seen;
  if (text.empty()) throw InputError("--seeds: empty (give e.g. 1-40 or 2,4,9)");
  size_t a = 0;
  while (a <= text.size()) {
    size_t b = text.find(',', a);
    if (b == std::string::npos) b = text.size();
    const std::string part = text.substr(a, b - a);
    if (part.empty()) throw InputError("--seeds '" + text + "': an empty item between commas");
    const size_t dash = part.find('-');
    uint64_t lo = 0, hi = 0;
    if (dash == std::string::npos) {
      lo = hi = parse_seed(part, part);
    } else {
      lo = parse_seed(part.substr(0, dash), part);
      hi = parse_seed(part.substr(dash + 1), part);
      if (lo > hi) throw InputError("--seeds: range '" + part + "' runs backwards (want A <= B)");
    }
    if (hi - lo >= kMaxSeeds || out.size() + (hi - lo + 1) > kMaxSeeds)
      throw InputError("--seeds '" + text + "': more than " + std::to_string(kMaxSeeds) + " seeds");
    for (uint64_t s = lo;; ++s) {
      if (seen.insert(s).second) out.push_back(s);
      if (s == hi) break;
    }
    a = b + 1;
  }
  return out;
}

const std::vector<RunEntry>& eval_entries() {
  static const std::vector<RunEntry> entries = {
      {"glove", "glove pose top-1 / hand position error on sim:glove (drift + clutter), ours vs the seed's matcher",
       run_glove_eval, /*flags=*/{}, /*takes_seeds=*/true},
      {"board",
       "board: --dataset DIR (hand detected, ten-digit accuracy, confusion; default vs seed model) or --source "
       "sim:board[?variant=mono|stereo|ir] (skin error, cursor error, clicks, distance error, IR detection)",
       run_board_eval,
       {{"dataset", "dataset", "labelled photos DIR/<digit>/*.JPG to score instead of --source"}}},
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
        {"model", "model_db", "with --dataset: the database of 'handsight gestures train'; else seed | shape, the classifier"}}},
  };
  return entries;
}

}  // namespace handsight
