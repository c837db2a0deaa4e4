// geometry/rotation.hpp against OpenCV's Rodrigues: the Euler convention, its inverse, the
// angle between rotations and the viewing-ray rotation.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <opencv2/calib3d.hpp>

#include "handsight/geometry/rotation.hpp"

using namespace handsight;

namespace {

constexpr double kDeg = CV_PI / 180.0;

cv::Matx33d rodrigues(const cv::Vec3d& v) {
  cv::Matx33d R;
  cv::Rodrigues(v, R);
  return R;
}

double max_abs_difference(const cv::Matx33d& a, const cv::Matx33d& b) {
  double m = 0;
  for (int i = 0; i < 9; ++i) m = std::max(m, std::abs(a.val[i] - b.val[i]));
  return m;
}

}  // namespace

TEST(Rotation, XyzDegreesAreRotationsAboutTheCameraAxesInTheOrderXYZ) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-170, 170);
  for (int i = 0; i < 200; ++i) {
    const double rx = u(rng), ry = u(rng), rz = u(rng);
    const cv::Matx33d oracle =
        rodrigues({0, 0, rz * kDeg}) * rodrigues({0, ry * kDeg, 0}) * rodrigues({rx * kDeg, 0, 0});
    EXPECT_LT(max_abs_difference(rotation_xyz_deg(rx, ry, rz), oracle), 1e-12) << rx << " " << ry << " " << rz;
  }
  // (0, 35, 0) turns the x axis towards -z (Ry's right-handed sense) and keeps y.
  const cv::Vec3d x = rotation_xyz_deg(0, 35, 0) * cv::Vec3d(1, 0, 0);
  EXPECT_NEAR(x[0], std::cos(35 * kDeg), 1e-12);
  EXPECT_NEAR(x[2], -std::sin(35 * kDeg), 1e-12);
}

TEST(Rotation, XyzDegreesOfInvertsTheConvention) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-179, 179), half(-89, 89);
  for (int i = 0; i < 200; ++i) {
    const cv::Vec3d r(u(rng), half(rng), u(rng));
    const cv::Vec3d back = xyz_deg_of(rotation_xyz_deg(r));
    EXPECT_LT(cv::norm(back - r), 1e-9) << r << " -> " << back;
  }
  // Gimbal lock: the angles differ but the rotation is the same.
  const cv::Matx33d lock = rotation_xyz_deg(20, 90, 50);
  EXPECT_LT(max_abs_difference(rotation_xyz_deg(xyz_deg_of(lock)), lock), 1e-9);
}

TEST(Rotation, AngleBetweenIsTheRodriguesAngleOfTheDifference) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int i = 0; i < 100; ++i) {
    const cv::Matx33d a = rodrigues({u(rng), u(rng), u(rng)}), b = rodrigues({u(rng), u(rng), u(rng)});
    cv::Vec3d v;
    cv::Rodrigues(a.t() * b, v);
    EXPECT_NEAR(rotation_angle_deg(a, b), cv::norm(v) / kDeg, 1e-6);
  }
  EXPECT_NEAR(rotation_angle_deg(rotation_xyz_deg(0, 0, 0), rotation_xyz_deg(0, 35, 0)), 35, 1e-9);
}

TEST(Rotation, RayRotationTurnsTheOpticalAxisOntoThePixelsRayAboutAnAxisInTheImagePlane) {
  const cv::Matx33d K(532.6, 0, 319.5, 0, 540.0, 239.5, 0, 0, 1);
  EXPECT_LT(max_abs_difference(ray_rotation(K, {319.5, 239.5}), cv::Matx33d::eye()), 1e-12);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> x(-200, 840), y(-100, 580);
  for (int i = 0; i < 200; ++i) {
    const cv::Point2d p(x(rng), y(rng));
    const cv::Matx33d R = ray_rotation(K, p);
    const cv::Vec3d ray = cv::normalize(cv::Vec3d((p.x - K(0, 2)) / K(0, 0), (p.y - K(1, 2)) / K(1, 1), 1));
    EXPECT_LT(cv::norm(R * cv::Vec3d(0, 0, 1) - ray), 1e-12);
    // The oracle: Rodrigues about z x ray by the angle between them.
    const cv::Vec3d axis = cv::Vec3d(0, 0, 1).cross(ray);
    const double angle = std::acos(ray[2]);
    EXPECT_LT(max_abs_difference(R, rodrigues(cv::normalize(axis) * angle)), 1e-12) << p;
  }
}
