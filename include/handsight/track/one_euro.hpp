#pragma once
// The 1€ filter of a 3-D point (Casiez, Roussel and Vogel, CHI 2012): a first-order low-pass
// whose cutoff rises with the speed, so slow moves are smoothed and fast ones lag little.
//   alpha(fc, dt) = 1 / (1 + tau / dt),  tau = 1 / (2 pi fc)
//   speed = |low-pass of (x - x_prev) / dt at d_cutoff|,  fc = min_cutoff + beta * speed
// The mocap app measures it against the Kalman filter (docs/experiments/mocap.md).
#include <opencv2/core.hpp>

namespace handsight::track {

struct OneEuroOptions {
  double min_cutoff_hz = 1.0;  ///< cutoff at rest
  double beta = 0.01;          ///< cutoff growth per mm/s of speed
  double d_cutoff_hz = 1.0;    ///< cutoff of the speed estimate
};

class OneEuroFilter {
 public:
  explicit OneEuroFilter(OneEuroOptions o = {}) : opt_(o) {}
  void reset(const cv::Point3d& x);
  bool initialised() const { return initialised_; }
  /// Filters a measurement taken dt seconds after the previous one (dt <= 0: returned as is).
  cv::Point3d filter(const cv::Point3d& x, double dt);
  cv::Point3d position() const { return x_; }
  /// The smoothing factor the filter uses for cutoff fc over dt (exposed for tests).
  static double alpha(double cutoff_hz, double dt);

 private:
  OneEuroOptions opt_;
  bool initialised_ = false;
  cv::Point3d x_{0, 0, 0};
  cv::Vec3d dx_{0, 0, 0};
};

}  // namespace handsight::track
