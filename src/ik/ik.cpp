// Analytic IK: shortest arc, look-at in a cone, two-bone IK (seed 001 §4.4).
#include "handsight/ik/ik.hpp"

#include <algorithm>
#include <cmath>

namespace handsight::ik {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = 1e-12;
double deg(double rad) { return rad * 180.0 / kPi; }
double rad(double deg) { return deg * kPi / 180.0; }

cv::Vec3d unit_or_zero(const cv::Vec3d& v) {
  const double n = cv::norm(v);
  return n > kEps ? v / n : cv::Vec3d(0, 0, 0);
}

/// Any unit vector perpendicular to the unit vector u.
cv::Vec3d perpendicular(const cv::Vec3d& u) {
  const cv::Vec3d other = std::abs(u[0]) < 0.9 ? cv::Vec3d(1, 0, 0) : cv::Vec3d(0, 1, 0);
  return unit_or_zero(u.cross(other));
}

cv::Matx33d skew(const cv::Vec3d& v) { return {0, -v[2], v[1], v[2], 0, -v[0], -v[1], v[0], 0}; }
}  // namespace

cv::Matx33d shortest_arc(const cv::Vec3d& from, const cv::Vec3d& to) {
  const cv::Vec3d a = unit_or_zero(from), b = unit_or_zero(to);
  if (a == cv::Vec3d(0, 0, 0) || b == cv::Vec3d(0, 0, 0)) return cv::Matx33d::eye();
  const double d = a.dot(b);
  if (d < -1 + 1e-12) {  // antiparallel: half a turn about any perpendicular axis
    const cv::Vec3d u = perpendicular(a);
    return 2.0 * (cv::Matx31d(u) * cv::Matx13d(u[0], u[1], u[2])) - cv::Matx33d::eye();
  }
  // Rodrigues with c = a x b, |c| = sin, d = cos: R = I + [c] + [c]^2 / (1 + d) (Melax's
  // half-angle quaternion written as a matrix).
  const cv::Matx33d K = skew(a.cross(b));
  return cv::Matx33d::eye() + K + (K * K) * (1.0 / (1.0 + d));
}

cv::Matx33d axis_angle(const cv::Vec3d& axis, double angle_deg) {
  const cv::Vec3d u = unit_or_zero(axis);
  if (u == cv::Vec3d(0, 0, 0)) return cv::Matx33d::eye();
  const double t = rad(angle_deg), c = std::cos(t), s = std::sin(t);
  const cv::Matx33d K = skew(u);
  return cv::Matx33d::eye() + s * K + (1 - c) * (K * K);
}

double angle_deg(const cv::Vec3d& a, const cv::Vec3d& b) {
  const cv::Vec3d ua = unit_or_zero(a), ub = unit_or_zero(b);
  if (ua == cv::Vec3d(0, 0, 0) || ub == cv::Vec3d(0, 0, 0)) return 0;
  // atan2 of |a x b| and a . b: accurate near 0 and 180 where acos is not.
  return deg(std::atan2(cv::norm(ua.cross(ub)), ua.dot(ub)));
}

LookAt look_at(const cv::Vec3d& forward, const cv::Vec3d& to_target, double cone_deg) {
  LookAt r;
  const cv::Vec3d a = unit_or_zero(forward);
  r.direction = a;
  if (a == cv::Vec3d(0, 0, 0) || cv::norm(to_target) <= kEps) return r;
  const double half = std::clamp(cone_deg, 0.0, 360.0) / 2;
  const double ang = angle_deg(a, to_target);
  if (ang <= half) {
    r.rotation = shortest_arc(a, to_target);
    r.angle_deg = ang;
  } else {
    cv::Vec3d axis = a.cross(unit_or_zero(to_target));
    if (cv::norm(axis) < 1e-9) axis = perpendicular(a);
    r.rotation = axis_angle(axis, half);
    r.angle_deg = half;
    r.clamped = true;
  }
  r.direction = r.rotation * a;
  return r;
}

TwoBone two_bone(const cv::Vec3d& root, double a, double b, const cv::Vec3d& target, const cv::Vec3d& pole,
                 double swivel_deg, const TwoBoneLimits& limits) {
  TwoBone r;
  a = std::max(a, 0.0), b = std::max(b, 0.0);
  const cv::Vec3d to = target - root;
  const double c = cv::norm(to);
  cv::Vec3d p = unit_or_zero(pole);
  if (p == cv::Vec3d(0, 0, 0)) p = {0, -1, 0};
  // The root-target axis; a target at the root keeps an axis perpendicular to the pole.
  const cv::Vec3d dir = c > kEps ? to / c : perpendicular(p);
  // Inner elbow angle by the law of cosines: x = acos((a² + b² - c²) / 2ab), within the limits.
  double x = 180;
  if (a > kEps && b > kEps) x = deg(std::acos(std::clamp((a * a + b * b - c * c) / (2 * a * b), -1.0, 1.0)));
  r.stretched = c > a + b;
  const double lo = std::clamp(limits.elbow_min_deg, 0.0, 180.0);
  const double hi = std::clamp(limits.elbow_max_deg, lo, 180.0);
  x = std::clamp(x, lo, hi);
  r.elbow_deg = x;
  // The distance the arm spans at that angle, and the shoulder's angle between the axis and the upper arm.
  const double reach = std::sqrt(std::max(0.0, a * a + b * b - 2 * a * b * std::cos(rad(x))));
  double alpha = 0;
  if (reach > kEps && a > kEps)
    alpha = std::acos(std::clamp((a * a + reach * reach - b * b) / (2 * a * reach), -1.0, 1.0));
  // Bend plane: the pole made perpendicular to the axis, then swivelled about the axis.
  cv::Vec3d n = p - p.dot(dir) * dir;
  n = cv::norm(n) > 1e-9 ? n / cv::norm(n) : perpendicular(dir);
  r.swivel_deg = std::clamp(swivel_deg, std::min(limits.swivel_min_deg, limits.swivel_max_deg),
                            std::max(limits.swivel_min_deg, limits.swivel_max_deg));
  n = axis_angle(dir, r.swivel_deg) * n;
  r.mid = root + a * (std::cos(alpha) * dir + std::sin(alpha) * n);
  const cv::Vec3d toward = unit_or_zero(root + reach * dir - r.mid);
  r.end = r.mid + b * (toward == cv::Vec3d(0, 0, 0) ? dir : toward);
  r.error = cv::norm(r.end - target);
  r.reached = r.error <= 1e-6 * std::max(1.0, a + b);
  return r;
}

cv::Vec3d euler_zxy_deg(const cv::Matx33d& R) {
  // R = Rz Rx Ry: R(2,1) = sin x, R(0,1) = -sin z cos x, R(1,1) = cos z cos x,
  // R(2,0) = -cos x sin y, R(2,2) = cos x cos y.
  const double sx = std::clamp(R(2, 1), -1.0, 1.0);
  const double x = std::asin(sx);
  double z, y;
  if (std::abs(sx) < 1 - 1e-9) {
    z = std::atan2(-R(0, 1), R(1, 1));
    y = std::atan2(-R(2, 0), R(2, 2));
  } else {  // gimbal lock: z and y turn about the same axis; put it all in y
    z = 0;
    y = std::atan2(R(0, 2), R(0, 0));
  }
  return {deg(z), deg(x), deg(y)};
}

cv::Matx33d from_euler_zxy_deg(double z, double x, double y) {
  return axis_angle({0, 0, 1}, z) * axis_angle({1, 0, 0}, x) * axis_angle({0, 1, 0}, y);
}

}  // namespace handsight::ik
