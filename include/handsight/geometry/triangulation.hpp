#pragma once
// Triangulation of matched points: linear DLT (Hartley & Zisserman §12.2) and the mid-point
// of the common perpendicular of the two rays (seed 003 §3.3, after Takatsuka et al. 1998),
// for raw (distorted) pixels through a calibrated rig and for rectified pairs.
#include <vector>

#include <opencv2/core.hpp>

#include "handsight/geometry/camera_model.hpp"

namespace handsight::geometry {

/// DLT on two projection matrices and ideal (undistorted) image points.
cv::Point3d triangulate_dlt(const cv::Matx34d& P1, const cv::Matx34d& P2, const cv::Point2d& x1, const cv::Point2d& x2);

/// Mid-point of the shortest segment between rays c1 + s d1 and c2 + t d2. `gap` (optional)
/// receives that segment's length (how far the rays miss each other). Near-parallel rays
/// return the point on ray 1 nearest ray 2 at large depth.
cv::Point3d midpoint_of_rays(const cv::Point3d& c1, const cv::Vec3d& d1, const cv::Point3d& c2, const cv::Vec3d& d2,
                             double* gap = nullptr);

/// Triangulates raw pixels of a calibrated rig (distortion removed first). Results are in
/// the left camera frame (mm).
class RigTriangulator {
 public:
  explicit RigTriangulator(const StereoRig& rig);
  cv::Point3d dlt(const cv::Point2d& left_px, const cv::Point2d& right_px) const;
  cv::Point3d midpoint(const cv::Point2d& left_px, const cv::Point2d& right_px, double* gap = nullptr) const;
  std::vector<cv::Point3d> dlt(const std::vector<cv::Point2d>& left_px, const std::vector<cv::Point2d>& right_px) const;
  const StereoRig& rig() const { return rig_; }

 private:
  StereoRig rig_;
  cv::Matx34d P1_, P2_;       // normalised projections [I|0], [R|T]
  cv::Point3d right_centre_;  // right camera centre in the left frame: -R^T T
  cv::Matx33d Rt_;
};

/// Rectified pair: left pixel (x, y) with disparity d = x_left - x_right, through Q.
/// The result is in the rectified left frame; multiply by R1^T for the left camera frame.
cv::Point3d triangulate_rectified(const cv::Matx44d& Q, const cv::Point2d& left_px, double disparity);

}  // namespace handsight::geometry
