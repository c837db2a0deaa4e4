// handsight calibrate corners — the board's calibration (seed 002 §2.4): crosshairs at the four
// corners of the projected picture, one after another, in a full-screen window; the user holds
// the fingertip (mono, stereo) or the glove's LED (ir) on each until it is still for --hold
// frames. Camera -> screen homography (RANSAC when more points are given), OpenCV YAML written
// atomically with the source's camera / rig copied in (so `run board --calibration FILE` needs
// nothing else). A stereo source also gets the picture's plane from the corners in both views.
// On sim:board the simulator plays the user: the marks are its picture corners as seen. The
// work is run_corner_calibration (eval/calibrate.hpp); this file shows the crosshairs.
#include <cstdio>

#include <fmt/format.h>
#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>

#include "cli.hpp"
#include "handsight/core/error.hpp"
#include "handsight/eval/calibrate.hpp"

namespace handsight::cli {

namespace {

// The flags bind straight into the run's options (eval/calibrate.hpp): one set of defaults.
struct CornersArgs {
  CornersRunOptions run;
  std::string out = "corners.yml";
};

void calibrate(const CornersArgs& a) {
  CornersRunOptions o = a.run;
  // A person: the crosshairs full-screen, one after another (the simulator marks them itself).
  const char* win = "handsight calibrate corners";
  int shown = -1;
  o.progress = [&](const CornerProgress& p) {
    if (p.marked) return true;
    if (p.corner != shown) {
      if (shown < 0) {
        cv::namedWindow(win, cv::WINDOW_NORMAL);
        cv::setWindowProperty(win, cv::WND_PROP_FULLSCREEN, cv::WINDOW_FULLSCREEN);
      }
      shown = p.corner;
      const cv::Size screen(o.width, o.height);
      cv::Mat pic(screen, CV_8UC3, cv::Scalar(235, 235, 235));
      cv::drawMarker(pic, p.target, {0, 0, 255}, cv::MARKER_CROSS, 60, 3);
      cv::putText(pic, fmt::format("hold your {} on the cross ({} of 4)", o.mode == "ir" ? "LED" : "fingertip", p.corner + 1),
                  {screen.width / 4, screen.height / 2}, cv::FONT_HERSHEY_SIMPLEX, 1.0, {40, 40, 40}, 2, cv::LINE_AA);
      cv::imshow(win, pic);
    }
    return cv::waitKey(1) != 27;  // Esc cancels
  };
  const CornersRunResult r = run_corner_calibration(o, a.out);
  if (shown >= 0) cv::destroyWindow(win);
  const auto& cal = r.calibration;
  std::printf("corners: %zu points, residual %.3f px, screen %dx%d%s; wrote %s\n", cal.image_pts.size(),
              cal.residual_px, cal.screen_size.width, cal.screen_size.height,
              cal.plane ? ", plane from both views" : "", a.out.c_str());
}

}  // namespace

void register_corners_calibrate_command(Cli& cli) {
  auto a = std::make_shared<CornersArgs>();
  auto* c = cli.calibrate->add_subcommand(
      "corners", "the board: mark the projected picture's four corners; camera -> screen homography (OpenCV YAML)");
  c->add_option("--source,-s", a->run.source, "the board's camera (sim:board plays the user)")->capture_default_str();
  c->add_option("--out,-o", a->out, "corner calibration file, written atomically")->capture_default_str();
  c->add_option("--mode", a->run.mode, "what marks a corner: mono/stereo (fingertip) or ir (LED)")->capture_default_str();
  c->add_option("--skin", a->run.skin, "skin model for the fingertip")->capture_default_str();
  c->add_option("--width", a->run.width, "screen width, px")->capture_default_str();
  c->add_option("--height", a->run.height, "screen height, px")->capture_default_str();
  c->add_option("--hold", a->run.hold, "frames the mark must be held still")->capture_default_str();
  c->callback([a] { calibrate(*a); });
}

}  // namespace handsight::cli
