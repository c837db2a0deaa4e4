// The 1€ filter against its formulas written out (Casiez et al. 2012).
#include <cmath>

#include <gtest/gtest.h>

#include "handsight/track/one_euro.hpp"

namespace handsight::track {
namespace {

TEST(OneEuro, StepsFollowTheFormulas) {
  const OneEuroOptions o{.min_cutoff_hz = 1.0, .beta = 0.01, .d_cutoff_hz = 1.0};
  OneEuroFilter f(o);
  const double dt = 1.0 / 30;
  EXPECT_EQ(f.filter({0, 0, 0}, dt), cv::Point3d(0, 0, 0));  // the first sample starts it
  // A 30 mm step on x: speed 900 mm/s, low-passed at 1 Hz; cutoff 1 + 0.01 * that speed.
  const double tau_d = 1 / (2 * CV_PI * 1.0);
  const double ad = 1 / (1 + tau_d / dt);
  const double speed = ad * 900;
  const double fc = 1.0 + 0.01 * speed;
  const double a = 1 / (1 + (1 / (2 * CV_PI * fc)) / dt);
  const cv::Point3d y = f.filter({30, 0, 0}, dt);
  EXPECT_NEAR(y.x, a * 30, 1e-9);
  EXPECT_NEAR(y.y, 0, 1e-12);
  EXPECT_NEAR(OneEuroFilter::alpha(fc, dt), a, 1e-12);
}

TEST(OneEuro, SmoothsSlowJitterMoreThanFastMoves) {
  OneEuroFilter slow, fast;
  slow.reset({0, 0, 0});
  fast.reset({0, 0, 0});
  const double dt = 1.0 / 30;
  double slow_dev = 0, fast_lag = 0;
  for (int i = 1; i <= 60; ++i) {
    const double jitter = (i % 2 ? 2.0 : -2.0);  // ±2 mm noise at rest
    slow_dev = std::max(slow_dev, std::abs(slow.filter({jitter, 0, 0}, dt).x));
    const double x = 2000.0 * i * dt;  // 2 m/s
    fast_lag = x - fast.filter({x, 0, 0}, dt).x;
  }
  EXPECT_LT(slow_dev, 1.0);  // the jitter is more than halved
  // At 2 m/s the cutoff is ~21 Hz: the steady lag (speed x tau) is under 2 frames' travel.
  EXPECT_LT(fast_lag, 2 * 2000.0 * dt);
  EXPECT_GT(fast_lag, 0);
}

}  // namespace
}  // namespace handsight::track
