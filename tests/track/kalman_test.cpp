// Constant-velocity Kalman filter (seed 003 §4.3): smoothing of a static hold and tracking of
// a uniform motion.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "handsight/track/kalman.hpp"

using namespace handsight::track;

TEST(Kalman, StaticHoldIsSmoothed) {
  ConstantVelocityKalman k({50.0, 4.0, 1e5});
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 2.0);
  double raw = 0, filt = 0;
  int n = 0;
  for (int i = 0; i < 300; ++i) {
    const cv::Point3d z(10 + noise(rng), -20 + noise(rng), 600 + noise(rng));
    k.predict(1 / 30.0);
    k.correct(z);
    if (i < 30) continue;
    raw += (z.x - 10) * (z.x - 10);
    filt += (k.position().x - 10) * (k.position().x - 10);
    ++n;
  }
  EXPECT_LT(std::sqrt(filt / n), 0.5 * std::sqrt(raw / n));
  EXPECT_LT(k.position_sigma()[0], 2.0);
}

TEST(Kalman, UniformMotionIsTrackedWithItsVelocity) {
  ConstantVelocityKalman k({1000.0, 0.25, 1e5});
  EXPECT_FALSE(k.initialised());
  const cv::Vec3d v(120, -60, 30);  // mm/s
  for (int i = 0; i <= 90; ++i) {
    const double t = i / 30.0;
    k.predict(1 / 30.0);
    k.correct(cv::Point3d(v[0] * t, v[1] * t, 500 + v[2] * t));
  }
  EXPECT_TRUE(k.initialised());
  EXPECT_NEAR(k.velocity()[0], v[0], 3);
  EXPECT_NEAR(k.velocity()[1], v[1], 3);
  EXPECT_NEAR(k.position().x, v[0] * 3.0, 0.5);
  EXPECT_NEAR(k.position().z, 500 + v[2] * 3.0, 0.5);
  // Prediction alone moves along the velocity.
  const cv::Point3d before = k.position();
  k.predict(0.5);
  EXPECT_NEAR(k.position().x - before.x, v[0] * 0.5, 2);
}
