#include "handsight/geometry/rotation.hpp"

#include <algorithm>
#include <cmath>

namespace handsight {

namespace {
constexpr double kDeg = CV_PI / 180.0;
}

cv::Matx33d rotation_xyz_deg(double rx, double ry, double rz) {
  const double cx = std::cos(rx * kDeg), sx = std::sin(rx * kDeg);
  const double cy = std::cos(ry * kDeg), sy = std::sin(ry * kDeg);
  const double cz = std::cos(rz * kDeg), sz = std::sin(rz * kDeg);
  const cv::Matx33d Rx(1, 0, 0, 0, cx, -sx, 0, sx, cx), Ry(cy, 0, sy, 0, 1, 0, -sy, 0, cy),
      Rz(cz, -sz, 0, sz, cz, 0, 0, 0, 1);
  return Rz * Ry * Rx;
}

cv::Vec3d xyz_deg_of(const cv::Matx33d& R) {
  // R = Rz Ry Rx: R(2,0) = -sin(ry), R(2,1) = cos(ry) sin(rx), R(2,2) = cos(ry) cos(rx),
  // R(1,0) = sin(rz) cos(ry), R(0,0) = cos(rz) cos(ry).
  const double ry = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  if (std::abs(R(2, 0)) < 1 - 1e-12) {
    return {std::atan2(R(2, 1), R(2, 2)) / kDeg, ry / kDeg, std::atan2(R(1, 0), R(0, 0)) / kDeg};
  }
  // Gimbal lock (ry = +-90): only rz -+ rx is defined; report rx = 0.
  return {0.0, ry / kDeg, std::atan2(-R(0, 1), R(1, 1)) / kDeg};
}

double rotation_angle_deg(const cv::Matx33d& a, const cv::Matx33d& b) {
  const cv::Matx33d d = a.t() * b;
  const double c = std::clamp((d(0, 0) + d(1, 1) + d(2, 2) - 1) * 0.5, -1.0, 1.0);
  return std::acos(c) / kDeg;
}

cv::Matx33d ray_rotation(const cv::Matx33d& K, const cv::Point2d& pixel) {
  const cv::Vec3d d = cv::normalize(cv::Vec3d((pixel.x - K(0, 2)) / K(0, 0), (pixel.y - K(1, 2)) / K(1, 1), 1.0));
  // Rodrigues about axis z x d (= (-d.y, d.x, 0) / s) by the angle whose cosine is d.z.
  const double s = std::hypot(d[0], d[1]), c = d[2];
  if (s < 1e-12) return cv::Matx33d::eye();
  const double ux = -d[1] / s, uy = d[0] / s, t = 1 - c;
  return {c + ux * ux * t, ux * uy * t, uy * s, ux * uy * t, c + uy * uy * t, -ux * s, -uy * s, ux * s, c};
}

}  // namespace handsight
