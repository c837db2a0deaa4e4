// Constant-velocity Kalman filter (seed 003 §4.3). The axes are independent (the seed's
// assumption), so each axis is a 2-state filter; the 6-state matrices are kept for callers.
#include "handsight/track/kalman.hpp"

#include <cmath>

namespace handsight::track {

void ConstantVelocityKalman::reset(const cv::Point3d& z) {
  x_ = cv::Vec<double, 6>(z.x, z.y, z.z, 0, 0, 0);
  P_ = cv::Matx<double, 6, 6>::zeros();
  for (int i = 0; i < 3; ++i) {
    P_(i, i) = opt_.measurement_noise;
    P_(i + 3, i + 3) = opt_.initial_velocity_var;
  }
  initialised_ = true;
}

void ConstantVelocityKalman::predict(double dt) {
  if (!initialised_) return;
  // Q of a white-noise acceleration q: [dt³/3 dt²/2; dt²/2 dt]·q per axis.
  const double q = opt_.process_noise, q11 = q * dt * dt * dt / 3, q12 = q * dt * dt / 2, q22 = q * dt;
  for (int a = 0; a < 3; ++a) {
    const int p = a, v = a + 3;
    x_(p) += dt * x_(v);
    const double pp = P_(p, p), pv = P_(p, v), vv = P_(v, v);
    P_(p, p) = pp + 2 * dt * pv + dt * dt * vv + q11;
    P_(p, v) = P_(v, p) = pv + dt * vv + q12;
    P_(v, v) = vv + q22;
  }
}

void ConstantVelocityKalman::correct(const cv::Point3d& z) {
  if (!initialised_) return reset(z);
  const double zz[3] = {z.x, z.y, z.z};
  for (int a = 0; a < 3; ++a) {
    const int p = a, v = a + 3;
    const double s = P_(p, p) + opt_.measurement_noise;
    const double kp = P_(p, p) / s, kv = P_(v, p) / s;
    const double r = zz[a] - x_(p);
    x_(p) += kp * r;
    x_(v) += kv * r;
    const double pp = P_(p, p), pv = P_(p, v), vv = P_(v, v);
    P_(p, p) = (1 - kp) * pp;
    P_(p, v) = P_(v, p) = (1 - kp) * pv;
    P_(v, v) = vv - kv * pv;
  }
}

cv::Vec3d ConstantVelocityKalman::position_sigma() const {
  return {std::sqrt(P_(0, 0)), std::sqrt(P_(1, 1)), std::sqrt(P_(2, 2))};
}

}  // namespace handsight::track
