// Rig models against their formulas: the depth sensor's quantisation and projector shadows,
// seed 003's calibration circle order, planes mapped through a camera's rays.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "handsight/sim/engine/depth_sensor.hpp"
#include "handsight/sim/engine/projector.hpp"
#include "handsight/sim/engine/rig.hpp"

using namespace handsight;
using namespace handsight::sim;

TEST(DepthSensor, QuantisationFollowsDisparitySteps) {
  DepthSensorModel m;
  // Oracle: z = f b / (round(8 f b / z) / 8), written out.
  for (double z : {500.0, 800.0, 1234.5, 2000.0, 3500.0}) {
    const double fb = m.focal_px * m.baseline_mm;
    EXPECT_DOUBLE_EQ(m.quantise(z), std::round(fb / (std::round(fb / z * 8) / 8)));
    EXPECT_LE(std::abs(m.quantise(z) - z), m.step_at(z) * 0.5 + 1.0);
  }
  // The step grows with z^2: distinct levels near 1 m are ~4x denser than near 2 m.
  EXPECT_NEAR(m.step_at(2000) / m.step_at(1000), 4.0, 1e-9);
  std::set<double> near, far;
  for (double z = 1000; z < 1100; z += 0.25) near.insert(m.quantise(z));
  for (double z = 2000; z < 2100; z += 0.25) far.insert(m.quantise(z));
  EXPECT_GT(near.size(), 3 * far.size());
}

TEST(DepthSensor, ShadowsBesideNearEdgesAndRangeLimits) {
  DepthSensorModel m;
  m.disparity_noise = 0;
  m.edge_dropout = 0;
  DepthSensor s(m, {200, 20}, 5);
  cv::Mat z(20, 200, CV_32FC1, cv::Scalar(2000));
  z(cv::Rect(50, 0, 50, 20)).setTo(1000);   // a near box
  z(cv::Rect(180, 0, 20, 20)).setTo(6000);  // beyond range
  cv::Mat d;
  s.measure(z, d, 99);
  const int shadow = static_cast<int>(std::lround(m.focal_px * m.baseline_mm * (1.0 / 1000 - 1.0 / 2000)));
  EXPECT_EQ(d.at<uint16_t>(10, 100), 0);  // just right of the near edge: shadow
  EXPECT_EQ(d.at<uint16_t>(10, 99 + shadow), 0);
  EXPECT_GT(d.at<uint16_t>(10, 101 + shadow), 0);  // past the shadow
  EXPECT_NEAR(d.at<uint16_t>(10, 75), 1000, m.step_at(1000));
  EXPECT_GT(d.at<uint16_t>(10, 49), 0);   // left of the box: no shadow
  EXPECT_EQ(d.at<uint16_t>(10, 190), 0);  // out of range
}

TEST(Projector, CirclesFollowSeed003Order) {
  const auto c = calibration_circles({1024, 768});
  // Lower-left first, upper-right last, rows bottom to top.
  EXPECT_LT(c[0].x, c[1].x);
  EXPECT_GT(c[0].y, c[3].y);
  EXPECT_GT(c[0].y, c[8].y);
  EXPECT_GT(c[8].x, c[0].x);
  EXPECT_DOUBLE_EQ(c[4].x, 512);
  EXPECT_DOUBLE_EQ(c[4].y, 384);
}

TEST(Rig, PlaneMapHitsThePlaneWhereTheCameraProjectsIt) {
  CameraModel cam = CameraModel::from_hfov({320, 240}, 60);
  cam.dist = {-0.1, 0.03, 0.0005, -0.0004, 0};
  const Rasterizer r(cam);
  // A plane 1 m away, tilted; plane units of 2 mm.
  const cv::Vec3d au = cv::normalize(cv::Vec3d(1, 0, 0.3)) * 2.0, av(0, 2, 0);
  const cv::Point3d origin(-300, -200, 1000);
  const PlaneMap m = map_plane(r, origin, au, av);
  for (const cv::Point2d uv : {cv::Point2d(50, 40), cv::Point2d(150, 100), cv::Point2d(260, 190)}) {
    const cv::Vec3d X = to_vec(origin) + au * uv.x + av * uv.y;
    const cv::Point2d px = cam.project(to_point(X));
    const int x = cvRound(px.x), y = cvRound(px.y);
    ASSERT_TRUE(x >= 0 && y >= 0 && x < 320 && y < 240);
    // The pixel's map value is within the pixel's footprint of uv (px was rounded): about
    // 3.6 mm per pixel at 1 m, 1.8 plane units, half of it each way plus the tilt's stretch.
    const double tol = X[2] / cam.fx() / 2.0 * 1.4;
    EXPECT_NEAR(m.u.at<float>(y, x), uv.x, tol);
    EXPECT_NEAR(m.v.at<float>(y, x), uv.y, tol);
    EXPECT_NEAR(m.z.at<float>(y, x), X[2], 3.0);
  }
}
