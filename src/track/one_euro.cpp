// The 1€ filter (Casiez et al. 2012), see one_euro.hpp.
#include "handsight/track/one_euro.hpp"

#include <cmath>

namespace handsight::track {

double OneEuroFilter::alpha(double cutoff_hz, double dt) {
  const double tau = 1.0 / (2 * CV_PI * cutoff_hz);
  return 1.0 / (1.0 + tau / dt);
}

void OneEuroFilter::reset(const cv::Point3d& x) {
  x_ = x;
  dx_ = {0, 0, 0};
  initialised_ = true;
}

cv::Point3d OneEuroFilter::filter(const cv::Point3d& x, double dt) {
  if (!initialised_ || !(dt > 0)) {
    if (!initialised_) reset(x);
    return x_;
  }
  const cv::Vec3d raw_dx((x.x - x_.x) / dt, (x.y - x_.y) / dt, (x.z - x_.z) / dt);
  const double ad = alpha(opt_.d_cutoff_hz, dt);
  dx_ = ad * raw_dx + (1 - ad) * dx_;
  const double cutoff = opt_.min_cutoff_hz + opt_.beta * cv::norm(dx_);
  const double a = alpha(cutoff, dt);
  x_ = a * x + (1 - a) * x_;
  return x_;
}

}  // namespace handsight::track
