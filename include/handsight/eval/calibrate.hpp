#pragma once
// The screen and corner calibrations run on a source, as `handsight calibrate screen|corners`
// and the studio's Screen and corners page both do (one implementation; the callers only show
// progress and report). Files are written atomically; nothing is written on error or when
// the run is cancelled (its `cancel` flag set from another thread: Cancelled is thrown at the
// next frame).
#include <atomic>
#include <functional>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "handsight/geometry/calibration.hpp"
#include "handsight/geometry/corners.hpp"
#include "handsight/geometry/screen_calibration.hpp"

namespace handsight {

struct ScreenRunOptions {
  std::string source;  ///< stereo source watching the screen (sim:desk?circles=1 shows the circles itself)
  std::string rig;     ///< rig file; "" = the source's own calibration
  int circles = 9, circle_frames = 10, settle = 2, width = 1024, height = 768;
  double min_difference = 25, min_circularity = 0.7;
  /// Progress: after each slot's frames (slot 0 the background, slot k circle k-1 shown).
  std::function<void(int slot, int slots)> on_slot;
  const std::atomic<bool>* cancel = nullptr;  ///< set = stop before the next frame (may be null)
};

struct ScreenRunResult {
  geometry::ScreenCalibration calibration;
  StereoRig rig;
  int found = 0;  ///< circles found in both views
  cv::Size screen;
};

/// Captures the circles from `o.source`, solves the plane and the world -> screen map and
/// writes `out` (with the rig, so the file alone calibrates the desk). On the simulator its
/// schedule and screen size are followed (circles=1 required). Throws InputError.
/// Cancelled when `o.cancel` is set before the end.
ScreenRunResult run_screen_calibration(ScreenRunOptions o, const std::string& out);

struct CornerProgress {
  int corner = 0;            ///< 0..3
  cv::Point2d target;        ///< the crosshair's screen position
  int held = 0;              ///< frames the mark has been still (a person marking)
  bool marked = false;       ///< this corner is done; `at` is the mark (left image)
  cv::Point2d at;
};

struct CornersRunOptions {
  std::string source = "sim:board";
  std::string mode = "mono";  ///< mono / stereo (fingertip) or ir (LED)
  std::string skin = "config/board/skin.yml";
  int width = 1024, height = 768, hold = 20, timeout_frames = 900;
  double still_px = 3;
  /// Called for every frame while a person marks a corner and once as each corner is marked;
  /// returning false cancels (Cancelled, nothing written). The caller shows the crosshair of `corner`.
  std::function<bool(const CornerProgress&)> progress;
  const std::atomic<bool>* cancel = nullptr;  ///< set = stop before the next frame (may be null)
};

struct CornersRunResult {
  geometry::CornerCalibration calibration;
  bool simulated = false;  ///< the simulator marked the corners (its truth)
};

/// Marks the projected picture's four corners on `o.source` (the simulator's truth on
/// sim:board, else the fingertip / LED held still on each crosshair), solves the homography
/// (and the plane for a calibrated stereo source) and writes `out` with the source's camera
/// or rig copied in. Throws InputError; Cancelled when `o.cancel` is set (or progress says so).
CornersRunResult run_corner_calibration(const CornersRunOptions& o, const std::string& out);

}  // namespace handsight
