// `handsight demo`'s desk (seed 003): the screen calibrated by the circle path, the app run with
// the paper's application (graph drawing) and its output sinks (TUIO, the X pointer when there
// is a display), then a short Table-1 replay for the report.
#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include <fmt/format.h>

#include "desk_eval.hpp"
#include "handsight/apps/desk/graph.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/paths.hpp"
#include "handsight/eval/desk.hpp"
#include "handsight/output/pointer.hpp"
#include "handsight/output/tuio.hpp"

namespace fs = std::filesystem;

namespace handsight {

namespace {
/// Hands the runner a sink the caller keeps reading after the run (the runner owns its sinks).
class SharedSink final : public ForwardingSink {
 public:
  explicit SharedSink(std::shared_ptr<EventSink> s) : ForwardingSink(*s), s_(std::move(s)) {}

 private:
  std::shared_ptr<EventSink> s_;
};
}  // namespace

DeskGraphDemo prepare_desk_graph_demo(const std::string& base_source, const std::string& out_dir) {
  fs::create_directories(out_dir);
  DeskGraphDemo d;
  d.screen_file = (fs::path(out_dir) / "screen.yml").string();
  d.screen = calibrate_sim_desk_screen(base_source, 1, d.screen_file);
  // The hand taps the graph's first node, then drags it across the screen (sim:desk targets and
  // drags; the node's place is the app's initial spring-embedder layout of the same file).
  d.graph_file = resolve_data_path("config/desk/graph.json");
  // The app relaxes the layout one step a frame; the drag starts near frame 100.
  const cv::Size ss = d.screen.screen_size;
  graph::GraphSession layout(graph::load_graph(d.graph_file, ss, graph::SpringOptions{}), ss);
  for (int i = 0; i < 100; ++i) layout.relax();
  const graph::Graph& g = layout.graph();
  d.node = g.ids.at(0);
  d.from = g.pos.at(0);
  d.to = cv::Point2d(std::clamp(ss.width - d.from.x, 150.0, ss.width - 150.0),
                     std::clamp(ss.height - d.from.y, 150.0, ss.height - 150.0));
  d.source = fmt::format("{}?targets={:.0f},{:.0f};{:.0f},{:.0f}&drags=1&hold_frames=15", base_source, d.from.x,
                         d.from.y, d.to.x, d.to.y);
  return d;
}

AppRunResult run_desk_demo(const AppSpec& spec, int64_t frames, const std::string& out_dir, bool progress) {
  const DeskGraphDemo demo = prepare_desk_graph_demo(spec.default_source, out_dir);
  const auto& screen = demo.screen;
  const std::string& screen_file = demo.screen_file;
  const std::string& graph_file = demo.graph_file;
  const std::string& source = demo.source;
  const cv::Point2d from = demo.from, to = demo.to;
  Config config;
  config.set_override("graph", graph_file);
  config.set_override("graph_out", (fs::path(out_dir) / "layout.json").string());
  std::vector<std::unique_ptr<EventSink>> sinks;
  auto tuio_sink = std::make_shared<TuioSink>(parse_tuio_target("127.0.0.1:3333"));
  const std::string tuio_name = tuio_sink->describe();
  sinks.push_back(std::make_unique<SharedSink>(tuio_sink));
  std::string mouse_line;
  const char* display = std::getenv("DISPLAY");
  if (display && *display) {
    try {
      auto m = make_pointer_sink("x11");
      mouse_line = "mouse -> " + m->describe() + " (moves and presses the desktop pointer)";
      sinks.push_back(std::move(m));
    } catch (const Error& e) {
      mouse_line = std::string("mouse: off (") + e.what() + ")";
    }
  } else {
    mouse_line =
        "mouse: off (no $DISPLAY; `handsight run desk --mouse x11` drives the desktop pointer, "
        "`--mouse uinput` a virtual one)";
  }
  AppRunResult r = run_app_to_folder(spec, source, frames, out_dir, config, progress, screen_file, std::move(sinks));
  r.notes.push_back(
      fmt::format("calibrate screen on sim:desk?circles=1 -> {}: RMS residual {:.3f} px, plane RMS "
                  "{:.3f} mm",
                  screen_file, screen.residual_px, screen.plane_rms_mm));
  r.notes.push_back(fmt::format("tuio -> {}: {} bundles (/tuio/2Dcur source, alive, set, fseq)", tuio_name,
                                tuio_sink->bundles_sent()));
  r.notes.push_back(mouse_line);
  // Which node the app grabbed is the app's own report: the layout it relaxes while the hand
  // comes in need not be where the prediction above put node `demo.node`.
  std::string grabbed;
  for (const auto& id : r.summary.value("graph_grabbed", nlohmann::json::array()))
    grabbed += (grabbed.empty() ? "" : ", ") + id.get<std::string>();
  r.notes.push_back(fmt::format(
      "graph drawing: config/desk/graph.json, the hand touches ({:.0f}, {:.0f}), where node '{}' is expected, "
      "and drags to ({:.0f}, {:.0f}); the app grabbed {} ({} grabs); final layout {}",
      from.x, from.y, demo.node, to.x, to.y, grabbed.empty() ? std::string("no node") : "node " + grabbed,
      r.summary.value("graph_drags", 0), (fs::path(out_dir) / "layout.json").string()));
  // Table 1 (seed 003 §5), replayed: the five targets, 100 samples each; touches over 300 frames.
  RunOptions eo;
  eo.source = spec.default_source;
  eo.frames = 300;
  eo.progress = false;
  const nlohmann::json t1 = run_desk_eval(eo);
  r.notes.push_back("Table 1 replay (handsight eval desk; paper's worst: 24.86 px, 9.28 mm):");
  r.notes.push_back(fmt::format("{:>12} {:>8} {:>8} {:>8} {:>8} {:>9} {:>9}", "target", "m.err.x", "std.x", "m.err.y",
                                "std.y", "m.dis.mm", "dis.std"));
  for (const auto& t : t1["targets"])
    r.notes.push_back(
        fmt::format("{:>12} {:>8.2f} {:>8.2f} {:>8.2f} {:>8.2f} {:>9.2f} {:>9.2f}",
                    fmt::format("({:.0f}, {:.0f})", t["screen"][0].get<double>(), t["screen"][1].get<double>()),
                    t["mean_err_x_px"].get<double>(), t["std_x_px"].get<double>(), t["mean_err_y_px"].get<double>(),
                    t["std_y_px"].get<double>(), t["mean_dist_err_mm"].get<double>(), t["std_dist_mm"].get<double>()));
  r.notes.push_back(fmt::format("touch precision {:.2f}, recall {:.2f} over {} taps; press latency {} frames",
                                t1["touch_precision"].get<double>(), t1["touch_recall"].get<double>(),
                                t1["touches_true"].get<int64_t>(), t1["press_latency_frames"].get<double>()));
  r.summary["table1_worst_mean_screen_err_px"] = t1["worst_mean_screen_err_px"];
  r.summary["table1_worst_mean_dist_err_mm"] = t1["worst_mean_dist_err_mm"];
  r.summary["touch_precision"] = t1["touch_precision"];
  r.summary["touch_recall"] = t1["touch_recall"];
  r.summary["tuio_bundles"] = tuio_sink->bundles_sent();
  return r;
}

}  // namespace handsight
