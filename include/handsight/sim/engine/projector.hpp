#pragma once
// Projected screens for the desk (seed 003) and board (seed 002) scenes: a rectangle of
// screen pixels (e.g. 1024x768) mapped onto a physical plane, its picture content, the 9
// calibration circles of seed 003 (Figure 2) and a front projector (pinhole) for the board.
#include <array>
#include <cstdint>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "handsight/geometry/camera_model.hpp"
#include "handsight/sim/engine/rig.hpp"

namespace handsight::sim {

/// A flat screen: screen pixel (u, v) sits at origin + u * axis_u + v * axis_v (camera
/// frame, mm; axis_u/axis_v are mm per screen pixel along the screen's rows/columns).
struct ScreenPlane {
  cv::Size pixels{1024, 768};
  cv::Point3d origin;  ///< top-left corner of pixel (0, 0)'s area, i.e. screen point (0, 0)
  cv::Vec3d axis_u, axis_v;

  cv::Point3d point(double u, double v) const { return to_point(to_vec(origin) + axis_u * u + axis_v * v); }
  /// Unit normal (axis_u x axis_v direction, pointing to the side the camera looks from
  /// when `towards` is given: normal . (towards - origin) > 0).
  cv::Vec3d normal(const cv::Point3d& towards = {0, 0, 0}) const;
  /// Plane a x + b y + c z + d = 0 with unit (a, b, c) pointing towards `towards`.
  cv::Vec4d plane(const cv::Point3d& towards = {0, 0, 0}) const;
  /// Signed distance of X from the plane (positive on the `towards` side), mm.
  double distance(const cv::Point3d& X, const cv::Point3d& towards = {0, 0, 0}) const;
  /// Screen coordinates of X's orthogonal projection onto the plane.
  cv::Point2d to_screen(const cv::Point3d& X) const;
  /// Corners (0,0), (w,0), (w,h), (0,h): clockwise from top-left on the screen.
  std::array<cv::Point3d, 4> corners() const;
  /// {"size":[w,h],"plane":[a,b,c,d],"corners3d":[[x,y,z]*4]}
  nlohmann::json to_json(const cv::Point3d& towards = {0, 0, 0}) const;
  void write(cv::FileStorage& fs, const std::string& prefix) const;
};

/// Builds a centred rectangle of width_mm x height_mm with the given unit row/column
/// directions; `pixels` sets the screen resolution.
ScreenPlane make_screen(cv::Size pixels, const cv::Point3d& centre, const cv::Vec3d& row_dir, const cv::Vec3d& col_dir,
                        double width_mm, double height_mm);

/// The 9 calibration circle centres of seed 003, in presentation order: 3 rows, from the
/// lower-left circle to the upper-right one (row by row, left to right, bottom row first),
/// inset by `margin` (fraction of the screen size).
std::array<cv::Point2d, 9> calibration_circles(cv::Size screen, double margin = 0.15);

/// A light "desktop" picture (seed 003: a light-coloured image on the desk; seed 002: a
/// computer's video): windows with title bars, text lines, icons and a graph drawing.
/// Deterministic in `seed`. With `windows` = false only the light desktop gradient (a plain,
/// bright picture: seed 003 §6.2, "only images almost bright everywhere are suitable").
cv::Mat make_screen_content(cv::Size size, uint64_t seed, bool windows = true);

/// A front projector: a pinhole (no distortion) placed in the camera frame.
struct Projector {
  CameraModel lens;              ///< size = projected picture resolution
  RigidPose cam_from_projector;  ///< X_cam = R X_proj + t

  /// Picture pixel (u, v) lands where its ray meets the plane n.X + d = 0 (camera frame).
  cv::Point3d hit(const cv::Point2d& uv, const cv::Vec4d& plane) const;
  /// Picture pixel lighting camera-frame point X (may fall outside the picture).
  cv::Point2d pixel_of(const cv::Point3d& X) const;
};

}  // namespace handsight::sim
