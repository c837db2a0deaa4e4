#pragma once
// The board's corner calibration (seed 002 §2.4, Appendix C's Warper): the four corners of
// the projected picture as the camera sees them (more points allowed: RANSAC then) and the
// homography that maps camera pixels to screen pixels. OpenCV YAML, kind
// "handsight.board_corners"; written by `handsight calibrate corners`.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace handsight::geometry {

struct CornerCalibration {
  cv::Size image_size;                  ///< camera image the points were marked in
  cv::Size screen_size{1024, 768};      ///< the projected picture, px
  std::vector<cv::Point2d> image_pts;   ///< marked points in the camera image
  std::vector<cv::Point2d> screen_pts;  ///< the screen points they are (corners first)
  cv::Matx33d H = cv::Matx33d::eye();   ///< camera px -> screen px
  double residual_px = 0;               ///< RMS screen error of the marked points
  std::optional<cv::Vec4d> plane;       ///< stereo: the picture's plane n.X + d = 0 (left camera, mm)

  /// Screen corners (0,0) (W,0) (W,H) (0,H) in that order.
  static std::vector<cv::Point2d> screen_corners(cv::Size screen);
  /// Solves H from the point pairs: exact for 4 (getPerspectiveTransform), RANSAC (3 px) for
  /// more. Throws InputError for fewer than 4, mismatched counts or a degenerate layout.
  static CornerCalibration solve(cv::Size image_size, cv::Size screen_size, std::vector<cv::Point2d> image_pts,
                                 std::vector<cv::Point2d> screen_pts);
  cv::Point2d to_screen(const cv::Point2d& image_px) const;

  /// Writes atomically; `extra` may add keys (the camera or rig the points were marked with).
  void save(const std::string& path, const std::function<void(cv::FileStorage&)>& extra = {}) const;
  /// Throws InputError naming the file and the reason (missing, not YAML, wrong kind, keys).
  static CornerCalibration load(const std::string& path);
  static CornerCalibration from_yaml(const std::string& yaml, const std::string& what);
  /// True when the document is a corner calibration.
  static bool is_corner_document(const std::string& yaml);
};

}  // namespace handsight::geometry
