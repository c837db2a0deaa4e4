#pragma once
// Screen calibration of an augmented desk (seed 003 §3.3-3.4), the second step after the
// stereo rig: N circles shown one after another on the screen; each centroid found in both
// views by background subtraction and a circularity check; triangulated; an SVD plane fit and
// the 2x4 least-squares world -> screen map. The result is an OpenCV YAML file of its own
// (the rig stays in its file), written atomically.
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "handsight/core/source.hpp"
#include "handsight/geometry/camera_model.hpp"
#include "handsight/geometry/planes.hpp"

namespace handsight::geometry {

/// Screen centres of n calibration circles (seed 003 Figure 2): a grid of ceil(sqrt(n))
/// columns inside `margin` of each edge, lower-left first, row by row, upper-right last.
std::vector<cv::Point2d> screen_circle_layout(cv::Size screen, int n = 9, double margin = 0.15);

struct CircleDetectOptions {
  double min_difference = 25;       ///< grey levels between background and circle
  double min_circularity = 0.7;     ///< 4·pi·area / perimeter²
  int min_area = 10;                ///< px
  double max_area_fraction = 0.02;  ///< of the image
};

struct CircleDetection {
  bool found = false;
  cv::Point2d centroid{0, 0};  ///< difference-weighted, px
  double area = 0, circularity = 0;
  std::string why;  ///< when not found: what failed
};

/// The circle in `shown` that is not in `background` (both CV_8UC1 or CV_32FC1, same size).
CircleDetection detect_circle(const cv::Mat& background, const cv::Mat& shown, const CircleDetectOptions& o = {});

/// One circle's result in a calibration report.
struct CircleResult {
  int index = 0;
  cv::Point2d screen{0, 0};
  bool found = false;
  std::string why;
  cv::Point2d left{0, 0}, right{0, 0};
  cv::Point3d world{0, 0, 0};
  double ray_gap_mm = 0;          ///< how far the two rays miss each other
  double screen_residual_px = 0;  ///< |map(world) - screen|
  double plane_residual_mm = 0;   ///< signed distance of world from the fitted plane
};

struct ScreenCalibration {
  cv::Size screen_size{1024, 768};  ///< screen pixels
  cv::Size image_size{0, 0};        ///< camera images it was made for
  Plane plane;                      ///< left camera frame, normal towards the cameras
  WorldToScreenMap map;
  double residual_px = 0;   ///< RMS screen residual over the circles used
  double plane_rms_mm = 0;  ///< RMS plane residual
  std::vector<CircleResult> circles;

  /// The point of the plane that maps to screen pixel s (A [P;1] = s with n·P + d = 0).
  cv::Point3d screen_to_world(const cv::Point2d& s) const;
  /// Writes the YAML document atomically (temp file + rename). Throws Error. With `rig`, the
  /// rig's keys (M1 D1 M2 D2 R T ...) go into the same file, so it alone calibrates the desk
  /// (`handsight run desk --calibration screen.yml`).
  void save(const std::string& path, const StereoRig* rig = nullptr) const;
  std::string to_yaml(const StereoRig* rig = nullptr) const;
  /// True when a FileStorage document holds a screen calibration (its world_to_screen key).
  static bool is_screen_document(const cv::FileStorage& fs);
  /// Throws InputError naming the file and what is wrong (missing, not YAML, key missing, bad
  /// values).
  static ScreenCalibration load(const std::string& path);
  static ScreenCalibration from_yaml(const std::string& text, const std::string& what);
};

/// Solves the calibration from the circles found (those with found = true and left/right
/// set). Throws InputError when fewer than `min_circles` were found, naming each missing one.
ScreenCalibration solve_screen_calibration(const StereoRig& rig, cv::Size screen_size,
                                           std::vector<CircleResult> circles, int min_circles = 6);

struct ScreenCaptureOptions {
  int circles = 9;
  int circle_frames = 10;  ///< frames per slot: slot 0 background, slot k shows circle k-1
  int settle_frames = 2;   ///< frames at the start of each slot left out (display and camera lag)
  double margin = 0.15;
  CircleDetectOptions detect;
  /// Called after each slot's frames are read (slot 0 the background, slot k circle k-1),
  /// with the slot count; for progress (the studio's page). May be empty.
  std::function<void(int slot, int slots)> on_slot;
  /// Checked before every frame: set = stop (throws Cancelled). May be null.
  const std::atomic<bool>* cancel = nullptr;
};

/// Reads (circles + 1) slots of circle_frames stereo frames from `src` (frame i belongs to slot
/// i / circle_frames), averages each slot's frames and detects every circle in both views.
/// Returns one CircleResult per circle (found or not, with the reason). Throws InputError when
/// the source ends early, is not stereo, or its images are not rig-sized; Cancelled when
/// `o.cancel` is set.
std::vector<CircleResult> capture_screen_circles(Source& src, const StereoRig& rig, cv::Size screen_size,
                                                 const ScreenCaptureOptions& o);

}  // namespace handsight::geometry
