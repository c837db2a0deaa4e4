// handsight calibrate screen — the desk's screen (seed 003 §3.3-3.4): circles shown one after
// another, found in both views, triangulated through the rig, SVD plane + 2x4 world -> screen
// map, residuals per circle, OpenCV YAML written atomically (nothing written on error). The
// work is run_screen_calibration (eval/calibrate.hpp), which the studio's page runs too.
#include <cstdio>
#include <filesystem>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"
#include "handsight/eval/calibrate.hpp"
#include "handsight/geometry/screen_calibration.hpp"
#include "handsight/io/sources.hpp"

namespace fs = std::filesystem;

namespace handsight::cli {

namespace {

// The flags bind straight into the run's options (eval/calibrate.hpp): one set of defaults.
struct ScreenArgs {
  ScreenRunOptions run;
  std::string out = "screen.yml", json, pattern;
};

void write_pattern(const ScreenArgs& a) {
  const cv::Size ss(a.run.width, a.run.height);
  const auto layout = geometry::screen_circle_layout(ss, a.run.circles);
  fs::create_directories(a.pattern);
  for (int k = 0; k <= a.run.circles; ++k) {
    cv::Mat img(ss, CV_8UC3, cv::Scalar(235, 235, 235));
    if (k > 0) {
      const cv::Point2d c = layout[static_cast<size_t>(k - 1)];
      cv::circle(img, cv::Point(cvRound(c.x * 16), cvRound(c.y * 16)), cvRound(ss.width * 0.022 * 16), {40, 20, 20},
                 cv::FILLED, cv::LINE_AA, 4);
    }
    std::vector<uchar> png;
    cv::imencode(".png", img, png);
    write_file_atomic(fs::path(a.pattern) / fmt::format("{:02d}_{}.png", k, k ? "circle" : "background"),
                      std::string(png.begin(), png.end()));
  }
  std::printf("wrote %d pictures to %s: show them full-screen in order, %d camera frames each\n", a.run.circles + 1,
              a.pattern.c_str(), a.run.circle_frames);
}

void run_screen(ScreenArgs a) {
  if (!a.pattern.empty()) return write_pattern(a);
  const ScreenRunOptions& o = a.run;
  if (o.source.empty()) throw InputError("calibrate screen: give --source (e.g. sim:desk?circles=1)");
  const ScreenRunResult r = run_screen_calibration(o, a.out);
  const geometry::ScreenCalibration& cal = r.calibration;
  for (const auto& c : cal.circles)
    if (!c.found)
      std::printf("circle %d at screen (%.0f, %.0f) not found: %s\n", c.index + 1, c.screen.x, c.screen.y,
                  c.why.c_str());
  std::printf("%-7s %-12s %-18s %-18s %10s %10s %9s\n", "circle", "screen", "left px", "right px", "screen px",
              "plane mm", "gap mm");
  nlohmann::json per = nlohmann::json::array();
  for (const auto& c : cal.circles) {
    if (!c.found) continue;
    std::printf("%-7d %5.0f,%-6.0f %8.2f,%-9.2f %8.2f,%-9.2f %10.3f %10.3f %9.3f\n", c.index + 1, c.screen.x,
                c.screen.y, c.left.x, c.left.y, c.right.x, c.right.y, c.screen_residual_px, c.plane_residual_mm,
                c.ray_gap_mm);
    per.push_back({{"index", c.index},
                   {"screen", {c.screen.x, c.screen.y}},
                   {"screen_residual_px", c.screen_residual_px},
                   {"plane_residual_mm", c.plane_residual_mm},
                   {"ray_gap_mm", c.ray_gap_mm}});
  }
  std::printf(
      "screen plane n = (%.4f, %.4f, %.4f), d = %.2f mm; RMS screen residual %.3f px, plane RMS %.3f mm; "
      "%d of %zu circles; wrote %s\n",
      cal.plane.normal[0], cal.plane.normal[1], cal.plane.normal[2], cal.plane.d, cal.residual_px, cal.plane_rms_mm,
      r.found, cal.circles.size(), a.out.c_str());
  write_json_output(a.json, {{"residual_px", cal.residual_px},
                             {"plane_rms_mm", cal.plane_rms_mm},
                             {"circles_found", r.found},
                             {"circles", per},
                             {"output", a.out}});
}

}  // namespace

void register_screen_calibrate_command(Cli& cli) {
  auto* c = cli.calibrate->add_subcommand(
      "screen", "desk screen plane and world->screen map from circles shown one after another (seed 003)");
  auto a = std::make_shared<ScreenArgs>();
  c->add_option("--source,-s", a->run.source, "stereo source watching the screen (sim:desk?circles=1 shows them itself)");
  c->add_option("--rig", a->run.rig, "stereo rig file (handsight calibrate stereo); default: the source's own calibration");
  c->add_option("--out,-o", a->out, "screen calibration file to write (OpenCV YAML)")->capture_default_str();
  c->add_option("--circles", a->run.circles, "circles shown (real screens)")->capture_default_str();
  c->add_option("--circle-frames", a->run.circle_frames, "frames per circle (and for the background before them)")
      ->capture_default_str();
  c->add_option("--settle", a->run.settle, "frames left out at the start of each circle")->capture_default_str();
  c->add_option("--screen-width", a->run.width, "screen width, px")->capture_default_str();
  c->add_option("--screen-height", a->run.height, "screen height, px")->capture_default_str();
  c->add_option("--min-difference", a->run.min_difference, "grey levels a circle must change")->capture_default_str();
  c->add_option("--min-circularity", a->run.min_circularity, "4 pi area / perimeter^2 a circle must reach")
      ->capture_default_str();
  c->add_option("--pattern", a->pattern, "only write the background + circle pictures to this folder (real screens)");
  c->add_option("--json", a->json, "write the report here as JSON");
  c->callback([a] { run_screen(*a); });
}

}  // namespace handsight::cli
