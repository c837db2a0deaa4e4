#pragma once
// The desk's simulator tooling (seed 003): the screen calibration of a sim:desk stream made the
// way a user makes it — `handsight calibrate screen` on the same rig with circles=1 — never from
// the simulator's truth; and the desk's demo run (graph drawing, TUIO, the pointer, Table 1).
#include <cstdint>
#include <string>

#include "handsight/core/app.hpp"
#include "handsight/eval/app_eval.hpp"
#include "handsight/geometry/screen_calibration.hpp"

namespace handsight {

/// Runs the circle calibration (geometry::capture_screen_circles + solve_screen_calibration) on
/// `stream_spec` with circles=1 (same rig options: width, height, baseline, screen size, seed).
/// With `out_path`, saves it with the rig's keys (one file calibrates the desk). Throws Error.
geometry::ScreenCalibration calibrate_sim_desk_screen(const std::string& stream_spec, uint64_t seed,
                                                      const std::string& out_path = "");

/// The graph-drawing scene of the demo, ready to run: the screen of `base_source` (a sim:desk
/// stream) calibrated into OUT/screen.yml, and a source whose hand taps the graph's first node
/// (config/desk/graph.json, where the app's layout puts it near frame 100) and drags it across
/// the screen. `handsight demo` and the studio's graph page run it.
struct DeskGraphDemo {
  std::string source;       ///< sim:desk?targets=...&drags=1&hold_frames=15
  std::string graph_file;   ///< config/desk/graph.json, resolved
  std::string screen_file;  ///< OUT/screen.yml
  geometry::ScreenCalibration screen;
  cv::Point2d from, to;  ///< the drag, screen px
  std::string node;      ///< the node dragged
};
DeskGraphDemo prepare_desk_graph_demo(const std::string& base_source, const std::string& out_dir);

/// `handsight demo`'s desk: the screen calibrated into OUT/screen.yml, the app run with the
/// graph (config/desk/graph.json) and a TUIO sink (and the X pointer when $DISPLAY is set), then
/// a short Table-1 replay; the report gets its figures and the TUIO / mouse lines.
AppRunResult run_desk_demo(const AppSpec& spec, int64_t frames, const std::string& out_dir, bool progress);

}  // namespace handsight
