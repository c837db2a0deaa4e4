#include "handsight/eval/entries.hpp"

#include "board_eval.hpp"
#include "desk_eval.hpp"
#include "geometry_bench.hpp"
#include "handsight/eval/gestures.hpp"
#include "glove_bench.hpp"
#include "mocap_eval.hpp"
#include "sim_bench.hpp"

#include <chrono>

#include "handsight/core/stats.hpp"

namespace handsight {

nlohmann::json time_ms(int warmup, int reps, const std::function<void()>& fn) {
  for (int i = 0; i < warmup; ++i) fn();
  std::vector<double> ms;
  ms.reserve(reps);
  for (int i = 0; i < reps; ++i) {
    const auto a = std::chrono::steady_clock::now();
    fn();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
  }
  return {{"median", median(ms)}, {"p90", quantile(ms, 0.9)}};
}

const std::vector<RunEntry>& bench_entries() {
  static const std::vector<RunEntry> entries = {
      {"board", "board ms per frame at 320x240..1280x960, mono and stereo, ours vs the seed's path, one thread",
       bench_board},
      {"desk", "desk ms per 640x480 stereo pair per stage, one thread; O(n) fingertip vs direct O(n*s) on 2,000 codes",
       bench_desk},
      {"gestures",
       "gestures ms per 640x480 depth+colour frame per stage (one thread), ms per query against 7,000 profiles",
       bench_gestures},
      {"glove",
       "glove per-frame path vs seed appendix A vs OpenCV chain on sim:glove 640x480; 100k-entry library query",
       bench_glove},
      {"mocap",
       "mocap ms per 640x480 stereo pair per stage, one thread; beside the seed's way (Haar on the full frame)",
       bench_mocap},
      {"sim", "render rate of every simulator scene at 640x480, one thread (--frames N, --set scene=NAME)", bench_sim},
      {"stereo_calib", "stereo calibration RMS/epipolar on opencv-doc left/right01-14: ours vs the stereo_calib sample",
       bench_stereo_calib},
  };
  return entries;
}

}  // namespace handsight
