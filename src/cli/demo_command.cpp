// handsight demo: every app that exists, on its simulator scene, into out/ + out/report.html.
#include <cstdio>
#include <filesystem>

#include "cli.hpp"
#include "handsight/apps/registry.hpp"
#include "handsight/core/app.hpp"
#include "handsight/core/error.hpp"
#include "handsight/eval/app_eval.hpp"
#include "handsight/eval/desk.hpp"
#include "handsight/eval/board.hpp"
#include "handsight/eval/gestures.hpp"

namespace fs = std::filesystem;

namespace handsight::cli {

void register_demo_command(Cli& cli) {
  struct Args {
    std::string out = "out";
    int64_t frames = -1;
    std::vector<std::string> only;
  };
  auto a = std::make_shared<Args>();
  cli.demo->add_option("--out,-o", a->out, "output folder")->capture_default_str();
  cli.demo->add_option("--frames,-n", a->frames, "frames per app (default: each app's own, a few hundred)");
  cli.demo->add_option("--app", a->only, "run only these apps (repeatable)");
  cli.demo->callback([a, &cli] {
    std::vector<AppRunResult> results;
    std::vector<std::string> failed;
    for (const auto& spec : app_specs()) {
      if (!spec.create) continue;
      if (!a->only.empty() && std::find(a->only.begin(), a->only.end(), spec.name) == a->only.end()) continue;
      const int64_t n = a->frames >= 0 ? a->frames : spec.demo_frames;
      std::fprintf(stderr, "demo: %s on %s, %lld frames ...\n", spec.name.c_str(), spec.default_source.c_str(),
                   static_cast<long long>(n));
      try {
        const std::string dir = (fs::path(a->out) / spec.name).string();
        // The desk needs its screen calibrated first and runs the paper's application with it.
        if (spec.name == "board") {  // three modes, each calibrated first (src/eval/board_eval.cpp)
          for (auto& r : run_board_demo(spec, n, dir, true)) results.push_back(std::move(r));
          continue;
        }
        results.push_back(spec.name == "desk"       ? run_desk_demo(spec, n, dir, true)
                          : spec.name == "gestures" ? run_gestures_demo(spec, n, dir, true)
                                                    : run_app_to_folder(spec, spec.default_source, n, dir, Config(), true));
      } catch (const Error& e) {
        std::fprintf(stderr, "demo: %s failed: %s\n", spec.name.c_str(), e.what());
        failed.push_back(spec.name);
      }
    }
    const std::string report = (fs::path(a->out) / "report.html").string();
    write_report(report, results);
    std::printf("\n%-10s %-18s %7s %8s %12s %12s %8s\n", "app", "source", "frames", "fps", "process ms", "latency ms",
                "events");
    for (const auto& r : results)
      std::printf("%-10s %-18s %7lld %8.1f %12.2f %12.2f %8lld\n", r.app.c_str(), r.source.c_str(),
                  static_cast<long long>(r.stats.frames_processed), r.stats.fps, r.stats.process_ms_median,
                  r.stats.latency_ms_median, static_cast<long long>(r.events));
    // One accuracy-and-speed line per app: its summary's numbers, then the speed.
    for (const auto& r : results) {
      std::string line;
      for (auto it = r.summary.begin(); it != r.summary.end(); ++it) {
        if (!it.value().is_number()) continue;
        char v[64];
        std::snprintf(v, sizeof v, it.value().is_number_integer() ? "%.0f" : "%.3g", it.value().get<double>());
        line += (line.empty() ? "" : ", ") + it.key() + " " + v;
      }
      std::printf("%-10s %s%s%.2f ms/frame median, %.2f p90\n", r.app.c_str(), line.c_str(), line.empty() ? "" : "; ",
                  r.stats.process_ms_median, r.stats.process_ms_p90);
    }
    for (const auto& r : results)
      for (const auto& n : r.notes) std::printf("%-10s %s\n", r.app.c_str(), n.c_str());
    for (const auto& spec : app_specs())
      if (!spec.create) std::printf("%-10s not built yet\n", spec.name.c_str());
    std::printf("\nwrote %s and %s/<app>/{annotated.avi,events.jsonl,snapshot.png}\n", report.c_str(), a->out.c_str());
    std::printf(
        "\nthe studio: run `handsight studio` (from the checkout: build/handsight studio; any app: --app desk) and "
        "open http://127.0.0.1:8080/ for the live view, settings, palette calibration, the glove library builder, "
        "graph drawing and every app's page (docs/studio.md)\n");
    if (!failed.empty()) cli.exit_code = 1;
  });
}

}  // namespace handsight::cli
