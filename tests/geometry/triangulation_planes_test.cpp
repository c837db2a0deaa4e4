// Triangulation against truth, plane fit, the 2x4 world->screen map (seed 003 §3.3-3.4)
// and the four-point / N-point plane maps (seed 002 §2.1.4).
#include <gtest/gtest.h>

#include <random>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"
#include "handsight/geometry/calibration.hpp"
#include "handsight/geometry/planes.hpp"
#include "handsight/geometry/triangulation.hpp"
#include "handsight/sim/scenes/chessboard.hpp"

using namespace handsight;
using namespace handsight::geometry;

namespace {
const StereoRig& rig() {
  static StereoRig r = sim::chessboard_scene_rig({640, 480}, 60.0);
  return r;
}
cv::Point3d random_point_at_depth(std::mt19937& g, double z) {
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  return {u(g) * z, u(g) * z * 0.75, z};
}
}  // namespace

TEST(Triangulation, ExactPointsAllMethods) {
  RigTriangulator tri(rig());
  std::mt19937 g(1);
  const Rectification rect = rectify(rig(), 0);
  for (int i = 0; i < 200; ++i) {
    const cv::Point3d X = random_point_at_depth(g, 500 + 10 * i);
    const cv::Point2d l = rig().left.project(X), r = rig().right.project(rig().to_right(X));
    EXPECT_LT(cv::norm(tri.dlt(l, r) - X), 1e-5 * X.z);
    double gap = 1;
    EXPECT_LT(cv::norm(tri.midpoint(l, r, &gap) - X), 1e-5 * X.z);
    EXPECT_LT(gap, 1e-5 * X.z);
    // Rectified input: project into the rectified cameras, triangulate through Q, rotate back.
    const cv::Vec3d xr = rect.R1 * cv::Vec3d(X.x, X.y, X.z);
    const cv::Vec3d h1 = rect.P1 * cv::Vec4d(xr[0], xr[1], xr[2], 1), h2 = rect.P2 * cv::Vec4d(xr[0], xr[1], xr[2], 1);
    const cv::Point2d pl(h1[0] / h1[2], h1[1] / h1[2]), pr(h2[0] / h2[2], h2[1] / h2[2]);
    EXPECT_NEAR(pl.y, pr.y, 1e-6);
    const cv::Point3d Xr = triangulate_rectified(rect.Q, pl, pl.x - pr.x);
    const cv::Vec3d back = rect.R1.t() * cv::Vec3d(Xr.x, Xr.y, Xr.z);
    EXPECT_LT(cv::norm(back - cv::Vec3d(X.x, X.y, X.z)), 1e-6 * X.z);
  }
}

TEST(Triangulation, DltAgreesWithOpenCV) {
  const cv::Matx34d P1(500, 0, 320, 0, 0, 500, 240, 0, 0, 0, 1, 0);
  cv::Matx33d R;
  cv::Rodrigues(cv::Vec3d(0.02, -0.1, 0.01), R);
  cv::Matx34d P2;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) P2(r, c) = R(r, c);
  P2(0, 3) = -60;
  P2(1, 3) = 2;
  P2(2, 3) = 1;
  P2 = cv::Matx33d(500, 0, 320, 0, 500, 240, 0, 0, 1) * P2;
  std::mt19937 g(3);
  std::normal_distribution<double> n(0, 0.5);
  for (int i = 0; i < 50; ++i) {
    const cv::Point3d X = random_point_at_depth(g, 800 + 20 * i);
    const cv::Vec4d Xh(X.x, X.y, X.z, 1);
    const cv::Vec3d a = P1 * Xh, b = P2 * Xh;
    const cv::Point2d x1(a[0] / a[2] + n(g), a[1] / a[2] + n(g)), x2(b[0] / b[2] + n(g), b[1] / b[2] + n(g));
    cv::Mat out;
    cv::triangulatePoints(cv::Mat(P1), cv::Mat(P2), cv::Mat(cv::Point2d(x1)).reshape(1, 2),
                          cv::Mat(cv::Point2d(x2)).reshape(1, 2), out);
    const cv::Point3d ocv(out.at<double>(0) / out.at<double>(3), out.at<double>(1) / out.at<double>(3),
                          out.at<double>(2) / out.at<double>(3));
    EXPECT_LT(cv::norm(triangulate_dlt(P1, P2, x1, x2) - ocv), 1e-6 * X.z);
  }
}

TEST(Triangulation, NoisyErrorConsistentWithRig) {
  // sigma = 0.25 px on every coordinate. First-order depth error of a rectified-like rig:
  // sigma_Z = Z^2 / (f B) * sigma_disparity with sigma_disparity = sqrt(2) sigma.
  RigTriangulator tri(rig());
  const double sigma = 0.25, f = rig().left.fx(), B = rig().baseline();
  for (double z : {1000.0, 2000.0}) {
    std::mt19937 g(static_cast<unsigned>(z));
    std::normal_distribution<double> n(0, sigma);
    double se_dlt = 0, se_mid = 0, se_z = 0;
    const int N = 3000;
    for (int i = 0; i < N; ++i) {
      const cv::Point3d X = random_point_at_depth(g, z);
      cv::Point2d l = rig().left.project(X), r = rig().right.project(rig().to_right(X));
      l += cv::Point2d(n(g), n(g));
      r += cv::Point2d(n(g), n(g));
      const cv::Point3d a = tri.dlt(l, r), b = tri.midpoint(l, r);
      se_dlt += std::pow(cv::norm(a - X), 2);
      se_mid += std::pow(cv::norm(b - X), 2);
      se_z += std::pow(a.z - X.z, 2);
    }
    const double rms_dlt = std::sqrt(se_dlt / N), rms_mid = std::sqrt(se_mid / N), rms_z = std::sqrt(se_z / N);
    const double predicted_z = z * z / (f * B) * std::sqrt(2.0) * sigma;
    std::printf(
        "[triangulation] Z %.0f mm, noise %.2f px: 3-D RMS error DLT %.2f mm, mid-point %.2f mm, depth RMS %.2f mm "
        "(first-order prediction %.2f mm)\n",
        z, sigma, rms_dlt, rms_mid, rms_z, predicted_z);
    EXPECT_GT(rms_z, 0.8 * predicted_z);
    EXPECT_LT(rms_z, 1.25 * predicted_z);
    EXPECT_LT(std::fabs(rms_mid / rms_dlt - 1), 0.1);
  }
}

TEST(Planes, FitExactAndNoisyPoints) {
  const cv::Vec3d n = cv::normalize(cv::Vec3d(0.2, -0.4, 0.89));
  const double d = -700;
  // Two in-plane directions.
  const cv::Vec3d e1 = cv::normalize(n.cross(cv::Vec3d(1, 0, 0))), e2 = n.cross(e1);
  const cv::Vec3d o = -d * n;
  std::vector<cv::Point3d> pts;
  for (int i = 0; i < 9; ++i) {
    const cv::Vec3d p = o + (i % 3 - 1) * 150.0 * e1 + (i / 3 - 1) * 100.0 * e2;
    pts.emplace_back(p[0], p[1], p[2]);
  }
  double rms = 1;
  Plane pl = fit_plane(pts, &rms);
  if (pl.normal.dot(n) < 0) pl.normal = -pl.normal, pl.d = -pl.d;
  EXPECT_LT(cv::norm(pl.normal - n), 1e-9);
  EXPECT_NEAR(pl.d, d, 1e-6);
  EXPECT_LT(rms, 1e-9);
  std::mt19937 g(5);
  std::normal_distribution<double> noise(0, 0.5);
  for (auto& p : pts) p += cv::Point3d(noise(g), noise(g), noise(g));
  pl = fit_plane(pts, &rms);
  EXPECT_LT(std::acos(std::min(1.0, std::fabs(pl.normal.dot(n)))), 0.02);
  EXPECT_LT(rms, 1.0);
  EXPECT_THROW(fit_plane({{0, 0, 0}, {1, 1, 1}}, nullptr), InputError);
  EXPECT_THROW(fit_plane({{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}}, nullptr), InputError);
}

TEST(Planes, WorldToScreenMapMatchesSeedFormula) {
  // Non-coplanar points: the seed's normal equations (Q^T Q)^-1 Q^T b are well posed and
  // must equal our SVD solution.
  cv::Matx<double, 2, 4> A(1.5, -0.2, 0.3, 640, 0.1, 1.4, -0.25, 360);
  std::mt19937 g(9);
  std::uniform_real_distribution<double> u(-300, 300);
  std::vector<cv::Point3d> W;
  std::vector<cv::Point2d> S;
  for (int i = 0; i < 12; ++i) {
    W.emplace_back(u(g), u(g), 600 + u(g) * 0.3);
    const cv::Vec2d s = A * cv::Vec4d(W.back().x, W.back().y, W.back().z, 1);
    S.emplace_back(s[0], s[1]);
  }
  double rms = 1;
  const WorldToScreenMap m = WorldToScreenMap::fit(W, S, &rms);
  EXPECT_LT(rms, 1e-6);
  cv::Mat Q = cv::Mat::zeros(24, 8, CV_64F), b(24, 1, CV_64F);
  for (int i = 0; i < 12; ++i) {
    const double r[4] = {W[i].x, W[i].y, W[i].z, 1};
    for (int c = 0; c < 4; ++c) Q.at<double>(2 * i, c) = Q.at<double>(2 * i + 1, 4 + c) = r[c];
    b.at<double>(2 * i) = S[i].x;
    b.at<double>(2 * i + 1) = S[i].y;
  }
  cv::Mat seed = (Q.t() * Q).inv() * Q.t() * b;
  for (int c = 0; c < 4; ++c) {
    EXPECT_NEAR(m.A(0, c), seed.at<double>(c), 1e-6 * (1 + std::fabs(seed.at<double>(c))));
    EXPECT_NEAR(m.A(1, c), seed.at<double>(4 + c), 1e-6 * (1 + std::fabs(seed.at<double>(4 + c))));
  }
  EXPECT_THROW(WorldToScreenMap::fit({W[0], W[1], W[2]}, {S[0], S[1], S[2]}), InputError);
  EXPECT_THROW(WorldToScreenMap::fit(W, {S[0]}), InputError);
}

TEST(Planes, ScreenCalibrationFromSimulatedStereo) {
  // Seed 003 §3.3-3.4 end to end on exact projections: a 3x3 grid of circle centres on a
  // tilted screen 900 mm away, seen by the (distorting) rig; triangulate with the mid-point
  // method, fit the plane and the 2x4 map, then map other screen points.
  RigTriangulator tri(rig());
  cv::Matx33d Rs;
  cv::Rodrigues(cv::Vec3d(0.5, 0.1, 0.05), Rs);
  const cv::Vec3d origin(-200, -120, 900);
  const double mm_per_px = 0.3;  // screen pixel pitch
  auto screen_to_world = [&](const cv::Point2d& s) {
    const cv::Vec3d p = origin + Rs * cv::Vec3d(s.x * mm_per_px, s.y * mm_per_px, 0);
    return cv::Point3d(p[0], p[1], p[2]);
  };
  auto observe = [&](const cv::Point2d& s) {
    const cv::Point3d X = screen_to_world(s);
    return tri.midpoint(rig().left.project(X), rig().right.project(rig().to_right(X)));
  };
  std::vector<cv::Point3d> W;
  std::vector<cv::Point2d> S;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      S.emplace_back(160 + 640 * i, 90 + 360 * j);
      W.push_back(observe(S.back()));
    }
  double plane_rms = 1;
  const Plane pl = fit_plane(W, &plane_rms);
  EXPECT_LT(plane_rms, 1e-3);
  EXPECT_GT(std::fabs(pl.normal.dot(Rs * cv::Vec3d(0, 0, 1))), 1 - 1e-9);
  const WorldToScreenMap m = WorldToScreenMap::fit(W, S);
  double worst = 0;
  for (double y = 0; y <= 1080; y += 120)
    for (double x = 0; x <= 1920; x += 160) {
      const cv::Point2d s(x, y);
      worst = std::max(worst, cv::norm(m.map(pl.project(observe(s))) - s));
    }
  std::printf("[screen map] plane RMS %.2g mm, worst 2x4-map screen error %.3g px\n", plane_rms, worst);
  EXPECT_LE(worst, 0.5);
}

TEST(PlaneMaps, FourPointMapIsExactAndMatchesOpenCV) {
  const std::vector<cv::Point2d> cam{{102.5, 80.25}, {530, 95}, {90, 400}, {560, 430.5}};  // LT RT LB RB
  const std::vector<cv::Point2d> scr{{0, 0}, {1920, 0}, {0, 1080}, {1920, 1080}};
  const PlaneMap m = four_point_map(cam, scr);
  for (int i = 0; i < 4; ++i) EXPECT_LT(cv::norm(m.map(cam[i]) - scr[i]), 1e-9);
  std::vector<cv::Point2f> a, b;
  for (int i = 0; i < 4; ++i) a.emplace_back(cam[i]), b.emplace_back(scr[i]);
  cv::Mat H = cv::getPerspectiveTransform(a, b, cv::DECOMP_SVD);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(m.H(r, c), H.at<double>(r, c), 1e-6 * (1 + std::fabs(H.at<double>(r, c))));
  const PlaneMap inv = m.inverse();
  EXPECT_LT(cv::norm(inv.map(cv::Point2d(960, 540)) - m.inverse().map(cv::Point2d(960, 540))), 1e-12);
  EXPECT_LT(cv::norm(m.map(inv.map(cv::Point2d(333, 777))) - cv::Point2d(333, 777)), 1e-8);
  EXPECT_THROW(four_point_map({{0, 0}, {1, 1}, {2, 2}, {0, 5}}, scr), InputError);
  EXPECT_THROW(four_point_map({{0, 0}, {1, 1}, {2, 2}}, scr), InputError);
}

TEST(PlaneMaps, RansacHomographyIgnoresOutliers) {
  const cv::Matx33d H(1.2, 0.05, 30, -0.03, 1.1, 12, 1e-4, 2e-4, 1);
  const PlaneMap truth{H};
  std::mt19937 g(11);
  std::uniform_real_distribution<double> u(0, 600);
  std::normal_distribution<double> n(0, 0.3);
  std::vector<cv::Point2d> src, dst;
  for (int i = 0; i < 60; ++i) {
    src.emplace_back(u(g), u(g));
    dst.push_back(truth.map(src.back()) + cv::Point2d(n(g), n(g)));
  }
  for (int i = 0; i < 12; ++i) dst[i * 5] += cv::Point2d(80 + u(g) * 0.1, -60);  // 20 % outliers
  std::vector<uchar> inl;
  const PlaneMap m = fit_plane_map(src, dst, 3.0, &inl);
  int outliers_flagged = 0;
  for (int i = 0; i < 12; ++i) outliers_flagged += inl[i * 5] == 0;
  EXPECT_EQ(outliers_flagged, 12);
  double worst = 0;
  for (double y = 0; y <= 600; y += 100)
    for (double x = 0; x <= 600; x += 100) worst = std::max(worst, cv::norm(m.map({x, y}) - truth.map({x, y})));
  EXPECT_LT(worst, 0.5);
  EXPECT_THROW(fit_plane_map({{0, 0}}, {{0, 0}}), InputError);
}
