#include "sim_bench.hpp"

#include <chrono>
#include <cstdio>

#include "handsight/core/error.hpp"
#include "handsight/core/progress.hpp"
#include "handsight/core/stats.hpp"
#include "handsight/sim/scene.hpp"

namespace handsight {

// Renders --frames frames (default 100) of each scene (or only --set scene=NAME) and reports
// per-frame render time and the rate a 1,000-frame evaluation would see. Set-up (ray tables,
// backdrops) is timed separately: it happens once per stream.
nlohmann::json bench_sim(const RunOptions& o) {
  const int64_t frames = o.frames > 0 ? o.frames : 100;
  const std::string only = o.get("scene", "");
  nlohmann::json out = nlohmann::json::object();
  bool found = only.empty();
  for (const auto& info : sim::scenes()) {
    if (!only.empty() && info.name != only) continue;
    found = true;
    std::vector<std::string> variants{""};
    if (info.name == "board") variants = {"variant=mono", "variant=stereo", "variant=ir"};
    for (const auto& v : variants) {
      sim::SceneOptions so;
      so.frames = frames;
      so.seed = o.seed;
      so.spec = SourceSpec::parse("sim:" + info.name + (v.empty() ? "" : "?" + v));
      const auto t0 = std::chrono::steady_clock::now();
      auto scene = info.create(so);
      const double setup_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::vector<double> ms;
      Progress bar("bench sim " + info.name, frames, o.progress);
      for (int64_t i = 0; i < frames; ++i) {
        Frame f;
        const auto a = std::chrono::steady_clock::now();
        scene->render(i, f);
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
        bar.tick();
      }
      bar.finish();
      const double mean_ms = mean(ms);
      const std::string key = info.name + (v.empty() ? "" : "_" + v.substr(v.find('=') + 1));
      out[key] = {{"setup_s", setup_s},
                  {"ms_per_frame", {{"median", median(ms)}, {"p90", quantile(ms, 0.9)}}},
                  {"fps", mean_ms > 0 ? 1000.0 / mean_ms : 0.0},
                  {"seconds_per_1000_frames", setup_s + mean_ms}};
    }
  }
  if (!found) throw InputError("bench sim: unknown scene '" + only + "'");
  return out;
}

}  // namespace handsight
