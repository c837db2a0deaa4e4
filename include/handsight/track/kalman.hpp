#pragma once
// Constant-velocity Kalman filter of a 3-D point (seed 003 §4.3): state (x y z vx vy vz),
// A = [I dt·I; 0 I], H = [I 0], process noise Q and observation noise R diagonal and constant
// (the seed estimates them from a static hold). Fixed-size matrices: no allocation per step.
#include <opencv2/core.hpp>

namespace handsight::track {

struct KalmanOptions {
  double process_noise = 50.0;        ///< Q: acceleration spectral density, mm²/s³ (white-noise acceleration model)
  double measurement_noise = 1.0;     ///< R: variance of each measured coordinate, mm²
  double initial_velocity_var = 1e5;  ///< P0 of the velocity states, (mm/s)²
};

class ConstantVelocityKalman {
 public:
  explicit ConstantVelocityKalman(KalmanOptions o = {}) : opt_(o) {}
  /// Starts at a measured position with zero velocity.
  void reset(const cv::Point3d& z);
  bool initialised() const { return initialised_; }
  /// A priori step over dt seconds (x- = A x, P- = A P A^T + Q).
  void predict(double dt);
  /// Correction with a measured position (K = P- H^T (H P- H^T + R)^-1, ...).
  void correct(const cv::Point3d& z);
  cv::Point3d position() const { return {x_(0), x_(1), x_(2)}; }
  cv::Vec3d velocity() const { return {x_(3), x_(4), x_(5)}; }
  /// Standard deviation of the position estimate along each axis, mm.
  cv::Vec3d position_sigma() const;
  const cv::Matx<double, 6, 6>& covariance() const { return P_; }
  const KalmanOptions& options() const { return opt_; }

 private:
  KalmanOptions opt_;
  bool initialised_ = false;
  cv::Vec<double, 6> x_ = cv::Vec<double, 6>::all(0);
  cv::Matx<double, 6, 6> P_ = cv::Matx<double, 6, 6>::eye();
};

}  // namespace handsight::track
