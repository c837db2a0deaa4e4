#pragma once
// 3-D rotations in the camera frame (x right, y down, z forward), the conventions the
// simulator renders with and the glove reports in:
//   rotation_xyz_deg(rx, ry, rz) = Rz(rz) * Ry(ry) * Rx(rx)   (degrees; R* the right-handed
//   elementary rotations), so (0, 35, 0) turns the hand 35 degrees about the image's vertical.
#include <opencv2/core/matx.hpp>
#include <opencv2/core/types.hpp>

namespace handsight {

cv::Matx33d rotation_xyz_deg(double rx, double ry, double rz);
inline cv::Matx33d rotation_xyz_deg(const cv::Vec3d& r) { return rotation_xyz_deg(r[0], r[1], r[2]); }
/// The inverse of rotation_xyz_deg: (rx, ry, rz) in degrees with ry in [-90, 90].
cv::Vec3d xyz_deg_of(const cv::Matx33d& R);
/// The angle of the rotation a^T b (how far apart a and b are), degrees in [0, 180].
double rotation_angle_deg(const cv::Matx33d& a, const cv::Matx33d& b);
/// The smallest rotation taking the optical axis (0, 0, 1) onto the viewing ray through
/// `pixel` of the pinhole K (axis perpendicular to both): how the camera would turn to look
/// straight at that point. Identity at the principal point.
cv::Matx33d ray_rotation(const cv::Matx33d& K, const cv::Point2d& pixel);

}  // namespace handsight
