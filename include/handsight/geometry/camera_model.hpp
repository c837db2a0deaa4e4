#pragma once
// Pinhole camera with OpenCV's lens distortion (k1 k2 p1 p2 k3) and a stereo rig, in the
// conventions of cv::calibrateCamera / cv::stereoCalibrate:
//   camera frame: x right, y down, z forward (millimetres);
//   a rig's right camera sees X_r = R * X_l + T.
// Shared by the simulator (rendering with exact truth) and the geometry module
// (calibration, triangulation), so truth and estimates use one convention.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "handsight/core/source.hpp"

namespace handsight {

struct CameraModel {
  cv::Size size{640, 480};
  cv::Matx33d K = cv::Matx33d::eye();
  cv::Vec<double, 5> dist{0, 0, 0, 0, 0};  ///< k1 k2 p1 p2 k3

  /// Ideal camera with a horizontal field of view in degrees, principal point at centre.
  static CameraModel from_hfov(cv::Size size, double hfov_deg);
  double fx() const { return K(0, 0); }
  double fy() const { return K(1, 1); }
  cv::Point2d principal_point() const { return {K(0, 2), K(1, 2)}; }

  /// Projects a point given in this camera's frame (z > 0) to distorted pixels.
  cv::Point2d project(const cv::Point3d& p_cam) const;
  std::vector<cv::Point2d> project(const std::vector<cv::Point3d>& p_cam) const;
  /// Distorted pixel -> undistorted normalised ray (x/z, y/z, 1).
  cv::Point3d ray(const cv::Point2d& pixel) const;

  /// OpenCV FileStorage keys: image_width, image_height, camera_matrix, distortion_coefficients
  /// (the names OpenCV's calibration sample writes), with an optional prefix.
  void write(cv::FileStorage& fs, const std::string& prefix = "") const;
  /// Throws InputError naming `what` when keys are missing or malformed.
  static CameraModel read(const cv::FileNode& root, const std::string& prefix, const std::string& what);
};

/// The matrix under `key` as CV_64F with `rows` rows. Throws InputError naming `what` and the
/// key when it is missing (followed by `hint`), malformed or not rows x cols numbers.
cv::Mat read_fs_matrix(const cv::FileNode& root, const char* key, int rows, int cols, const std::string& what,
                       const std::string& hint = "");

struct StereoRig {
  CameraModel left, right;
  cv::Matx33d R = cv::Matx33d::eye();  ///< left -> right rotation
  cv::Vec3d T{-60, 0, 0};              ///< left -> right translation, mm (right camera at +x: T.x < 0)

  double baseline() const { return cv::norm(T); }
  /// A point in the left camera frame expressed in the right camera frame.
  cv::Point3d to_right(const cv::Point3d& p_left) const;
  /// Keys: M1 D1 M2 D2 R T image_width image_height (as OpenCV's stereo_calib sample).
  void write(cv::FileStorage& fs) const;
  static StereoRig read(const cv::FileNode& root, const std::string& what);
  /// The rig in a source's or a file's calibration document (SourceCalibration::open()).
  static StereoRig read(const SourceCalibration& calibration, const std::string& what);
};

}  // namespace handsight
