// Calibration against simulator truth: sim:chessboard renders a board through a known
// distorting camera / rig; calibration must recover it (issue 4 targets).
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "handsight/geometry/calibration.hpp"
#include "handsight/sim/scene.hpp"
#include "handsight/sim/scenes/chessboard.hpp"

using namespace handsight;
using namespace handsight::geometry;

namespace {

std::unique_ptr<sim::Scene> make_scene(const std::string& spec) {
  sim::SceneOptions o;
  o.spec = SourceSpec::parse(spec);
  o.seed = 7;
  o.size = {640, 480};
  return sim::find_scene("chessboard").create(o);
}

/// How far the estimated distortion reprojects from the true one: the true ray through each
/// given pixel, projected with the true K and the estimated k1 k2 p1 p2 k3, vs the pixel.
/// (The full model's error is larger, dominated by the principal-point error, which is
/// checked on its own.) Returns the worst pixel difference.
double distortion_reprojection_px(const CameraModel& truth, const CameraModel& est,
                                  const std::vector<cv::Point2f>& where) {
  CameraModel mixed = truth;
  mixed.dist = est.dist;
  double worst = 0;
  for (const auto& p : where) {
    const cv::Point3d r = truth.ray({double(p.x), double(p.y)});
    worst = std::max(worst, cv::norm(mixed.project(r) - cv::Point2d(p.x, p.y)));
  }
  return worst;
}

/// A grid of pixels inside the convex hull of every detected corner (the calibrated region).
std::vector<cv::Point2f> covered_grid(const std::vector<BoardView>& views, cv::Size size) {
  std::vector<cv::Point2f> all, hull, out;
  for (const auto& v : views)
    if (v.detection.found) all.insert(all.end(), v.detection.corners.begin(), v.detection.corners.end());
  cv::convexHull(all, hull);
  for (int y = 0; y < size.height; y += 8)
    for (int x = 0; x < size.width; x += 8)
      if (cv::pointPolygonTest(hull, cv::Point2f(x, y), false) >= 0) out.emplace_back(x, y);
  return out;
}

std::vector<cv::Point2f> truth_corners(const nlohmann::json& j) {
  std::vector<cv::Point2f> c;
  for (const auto& p : j) c.emplace_back(p[0].get<float>(), p[1].get<float>());
  return c;
}

/// Mean |detected - truth| and the length of the mean offset (a systematic shift, e.g. a
/// half-pixel convention error, shows up in the latter).
std::pair<double, double> corner_errors(std::vector<cv::Point2f> found, const std::vector<cv::Point2f>& truth) {
  if (cv::norm(found.front() - truth.front()) > cv::norm(found.back() - truth.front()))
    std::reverse(found.begin(), found.end());  // 180° numbering
  double s = 0;
  cv::Point2d bias(0, 0);
  for (size_t i = 0; i < truth.size(); ++i) {
    s += cv::norm(found[i] - truth[i]);
    bias += cv::Point2d(found[i] - truth[i]);
  }
  return {s / truth.size(), cv::norm(bias) / truth.size()};
}

}  // namespace

TEST(SimChessboard, DeterministicAndCornersMatchTruth) {
  auto scene = make_scene("sim:chessboard");
  Frame a, b;
  scene->render(3, a);
  scene->render(3, b);
  ASSERT_EQ(a.kind, FrameKind::Color);
  EXPECT_EQ(cv::norm(a.color, b.color, cv::NORM_INF), 0.0);
  const BoardSpec board = BoardSpec::parse("9x6", 25);
  double worst = 0, worst_bias = 0;
  for (int i = 0; i < 6; ++i) {
    Frame f;
    scene->render(i, f);
    const BoardDetection d = detect_board(f.color, board);
    ASSERT_TRUE(d.found) << "frame " << i << ": " << d.reason;
    const auto [mean_abs, bias] = corner_errors(d.corners, truth_corners(f.truth["corners"]));
    worst = std::max(worst, mean_abs);
    worst_bias = std::max(worst_bias, bias);
  }
  std::printf("[sim corners] worst per-view mean error %.3f px, worst systematic offset %.3f px\n", worst, worst_bias);
  EXPECT_LT(worst, 0.2) << "mean detected-corner error vs rendered truth (px)";
  EXPECT_LT(worst_bias, 0.05) << "systematic offset between rendered truth and detection (px)";
}

TEST(SimChessboard, CameraCalibrationRecoversIntrinsics) {
  auto scene = make_scene("sim:chessboard");
  const BoardSpec board = BoardSpec::parse("9x6", 25);
  std::vector<BoardView> views;
  for (int i = 0; i < 16; ++i) {
    Frame f;
    scene->render(i, f);
    views.push_back({"frame" + std::to_string(i), detect_board(f.color, board)});
  }
  const CameraCalibration c = calibrate_camera(views, {640, 480}, board);
  const CameraModel truth = sim::chessboard_scene_rig({640, 480}).left;
  const double fx_err = std::fabs(c.camera.fx() / truth.fx() - 1), fy_err = std::fabs(c.camera.fy() / truth.fy() - 1);
  const double cx_err = std::fabs(c.camera.K(0, 2) / truth.K(0, 2) - 1),
               cy_err = std::fabs(c.camera.K(1, 2) / truth.K(1, 2) - 1);
  const auto grid = covered_grid(views, {640, 480});
  const double dist_px = distortion_reprojection_px(truth, c.camera, grid);
  std::printf(
      "[sim camera] rms %.4f px; fx %.4f%% fy %.4f%% cx %.4f%% cy %.4f%%; distortion reprojects within %.4f px over "
      "the %zu-pixel covered grid\n",
      c.rms_px, 100 * fx_err, 100 * fy_err, 100 * cx_err, 100 * cy_err, dist_px, grid.size());
  EXPECT_LT(fx_err, 0.005);
  EXPECT_LT(fy_err, 0.005);
  EXPECT_LT(cx_err, 0.005);
  EXPECT_LT(cy_err, 0.005);
  EXPECT_LT(dist_px, 0.1);
}

TEST(SimChessboard, StereoCalibrationRecoversBaseline) {
  auto scene = make_scene("sim:chessboard?stereo=1");
  const BoardSpec board = BoardSpec::parse("9x6", 25);
  std::vector<BoardView> L, R;
  for (int i = 0; i < 14; ++i) {
    Frame f;
    scene->render(i, f);
    ASSERT_EQ(f.kind, FrameKind::Stereo);
    L.push_back({"l" + std::to_string(i), detect_board(f.color, board)});
    R.push_back({"r" + std::to_string(i), detect_board(f.right, board)});
  }
  const StereoCalibration c = calibrate_stereo(L, R, {640, 480}, board);
  const StereoRig truth = sim::chessboard_scene_rig({640, 480});
  const double base_err = std::fabs(c.rig.baseline() / truth.baseline() - 1);
  cv::Vec3d dr;
  cv::Rodrigues(c.rig.R * truth.R.t(), dr);
  std::printf(
      "[sim stereo] rms %.4f px, epipolar %.4f px, baseline %.3f mm (truth %.3f, %.3f%%), rotation error %.4f deg, "
      "right fx %.4f%%\n",
      c.rms_px, c.epipolar_px, c.rig.baseline(), truth.baseline(), 100 * base_err, cv::norm(dr) * 180 / CV_PI,
      100 * std::fabs(c.rig.right.fx() / truth.right.fx() - 1));
  EXPECT_LT(base_err, 0.005);
  EXPECT_LT(cv::norm(dr) * 180 / CV_PI, 0.1);
  EXPECT_LT(std::fabs(c.rig.right.fx() / truth.right.fx() - 1), 0.005);
  const double right_px = distortion_reprojection_px(truth.right, c.rig.right, covered_grid(R, {640, 480}));
  std::printf("[sim stereo] right distortion reprojects within %.4f px\n", right_px);
  EXPECT_LT(right_px, 0.1);
}

TEST(SimChessboard, RejectionReasons) {
  auto scene = make_scene("sim:chessboard");
  Frame f;
  scene->render(0, f);
  const BoardSpec board = BoardSpec::parse("9x6", 25);
  cv::Mat blurred;
  cv::GaussianBlur(f.color, blurred, cv::Size(0, 0), 3.0);
  const BoardDetection b = detect_board(blurred, board);
  std::printf("[rejections] blurred: found %d, edge width %.2f px, reason '%s'\n", b.found, b.edge_width_px,
              b.reason.c_str());
  EXPECT_FALSE(b.found);
  EXPECT_EQ(b.reason.rfind("blurred", 0), 0u) << b.reason;
  const BoardDetection sharp = detect_board(f.color, board);
  ASSERT_TRUE(sharp.found);
  EXPECT_LT(sharp.edge_width_px, b.edge_width_px);
  // Cover the right half of the board: the detector sees only part of it.
  cv::Mat covered = f.color.clone();
  const float cut = 0.5f * (sharp.corners.front().x + sharp.corners.back().x);
  cv::rectangle(covered, cv::Point(static_cast<int>(cut), 0), cv::Point(covered.cols, covered.rows),
                cv::Scalar::all(128), cv::FILLED);
  const BoardDetection part = detect_board(covered, board);
  std::printf("[rejections] half covered: reason '%s'\n", part.reason.c_str());
  EXPECT_FALSE(part.found);
  EXPECT_FALSE(part.reason.empty());
}
