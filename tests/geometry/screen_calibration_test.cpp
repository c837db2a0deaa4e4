// Screen calibration (seed 003 §3.3-3.4): plane + 2x4 map recover a known screen from exact and
// noisy points; the circle detector on drawn frames; the file's round trip and its errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "expect_input_error.hpp"
#include "handsight/core/error.hpp"
#include "handsight/geometry/screen_calibration.hpp"

using namespace handsight;
using namespace handsight::geometry;
namespace fs = std::filesystem;

namespace {

// A 640 x 480 mm screen of 1024 x 768 px, tilted, 700 mm in front of the left camera.
struct KnownScreen {
  cv::Point3d origin{-300, -150, 650};
  cv::Vec3d u = cv::normalize(cv::Vec3d(1, 0, 0.2)) * (640.0 / 1024);
  cv::Vec3d v = cv::normalize(cv::Vec3d(0, 0.8, 0.6)) * (480.0 / 768);
  cv::Point3d at(const cv::Point2d& s) const {
    const cv::Vec3d p = cv::Vec3d(origin.x, origin.y, origin.z) + u * s.x + v * s.y;
    return {p[0], p[1], p[2]};
  }
  cv::Vec3d normal() const { return cv::normalize(u.cross(v)); }
};

StereoRig test_rig() {
  StereoRig r;
  r.left = r.right = CameraModel::from_hfov({640, 480}, 58);
  r.T = {-120, 0, 0};
  return r;
}

std::vector<CircleResult> circles_of(const KnownScreen& k, const StereoRig& rig, double noise_px, int n = 9) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0, noise_px);
  std::vector<CircleResult> out;
  const auto layout = screen_circle_layout({1024, 768}, n);
  for (int i = 0; i < n; ++i) {
    CircleResult c;
    c.index = i;
    c.screen = layout[static_cast<size_t>(i)];
    const cv::Point3d X = k.at(c.screen);
    c.left = rig.left.project(X) + cv::Point2d(g(rng), g(rng));
    c.right = rig.right.project(rig.to_right(X)) + cv::Point2d(g(rng), g(rng));
    c.found = true;
    out.push_back(c);
  }
  return out;
}

TEST(ScreenCalibration, LayoutIsSeedFigure2Order) {
  const auto c = screen_circle_layout({1024, 768}, 9);
  ASSERT_EQ(c.size(), 9u);
  EXPECT_NEAR(c[0].x, 0.15 * 1024, 1e-9);  // lower left first
  EXPECT_NEAR(c[0].y, 0.85 * 768, 1e-9);
  EXPECT_NEAR(c[8].x, 0.85 * 1024, 1e-9);  // upper right last
  EXPECT_NEAR(c[8].y, 0.15 * 768, 1e-9);
  EXPECT_NEAR(c[4].x, 512, 1e-9);
  EXPECT_THROW(screen_circle_layout({1024, 768}, 0), InputError);
}

TEST(ScreenCalibration, RecoversAKnownScreenFromExactAndNoisyPoints) {
  const KnownScreen k;
  const StereoRig rig = test_rig();
  for (double noise : {0.0, 0.1}) {  // px; 0.1 px is ~1.6 mm of depth at 900 mm here
    const ScreenCalibration cal = solve_screen_calibration(rig, {1024, 768}, circles_of(k, rig, noise));
    EXPECT_GT(std::abs(cal.plane.normal.dot(k.normal())), 1 - (noise > 0 ? 2e-3 : 1e-9));
    EXPECT_GT(cal.plane.d, 0);  // normal towards the camera
    double worst = 0;
    for (const cv::Point2d s :
         {cv::Point2d(100, 100), cv::Point2d(924, 668), cv::Point2d(512, 384), cv::Point2d(0, 768)}) {
      worst = std::max(worst, cv::norm(cal.map.map(k.at(s)) - s));
      EXPECT_LT(cv::norm(cal.screen_to_world(s) - k.at(s)), noise > 0 ? 3.0 : 1e-6);
    }
    EXPECT_LT(worst, noise > 0 ? 4.0 : 1e-6) << "noise " << noise;
    EXPECT_LT(cal.residual_px, noise > 0 ? 1.0 : 1e-6);
  }
}

TEST(ScreenCalibration, FewerThanSixCirclesIsAnErrorNamingTheMissingOnes) {
  const KnownScreen k;
  const StereoRig rig = test_rig();
  auto c = circles_of(k, rig, 0);
  for (int i : {1, 3, 5, 7}) c[static_cast<size_t>(i)].found = false, c[static_cast<size_t>(i)].why = "left view: gone";
  expect_input_error(
      [&] {
        solve_screen_calibration(rig, {1024, 768}, c);
      },
      {"only 5 of 9", "circle 4 at screen", "gone"});
  c[3].found = true;  // six are enough
  EXPECT_NO_THROW(solve_screen_calibration(rig, {1024, 768}, c));
}

TEST(ScreenCalibration, CircleDetectorFindsDrawnCirclesAndRejectsOtherChanges) {
  cv::Mat bg(480, 640, CV_8U);
  cv::RNG rng(4);
  rng.fill(bg, cv::RNG::UNIFORM, 200, 230);
  cv::Mat shown = bg.clone();
  cv::circle(shown, cv::Point(cvRound(321.4 * 16), cvRound(200.7 * 16)), 9 * 16, 40, cv::FILLED, cv::LINE_AA, 4);
  const CircleDetection d = detect_circle(bg, shown);
  ASSERT_TRUE(d.found) << d.why;
  EXPECT_NEAR(d.centroid.x, 321.4, 0.3);
  EXPECT_NEAR(d.centroid.y, 200.7, 0.3);
  EXPECT_GT(d.circularity, 0.8);
  EXPECT_FALSE(detect_circle(bg, bg).found);
  cv::Mat bar = bg.clone();
  cv::rectangle(bar, {100, 100}, {300, 106}, 40, cv::FILLED);
  const CircleDetection b = detect_circle(bg, bar);
  EXPECT_FALSE(b.found);
  EXPECT_NE(b.why.find("not round"), std::string::npos) << b.why;
  EXPECT_THROW(detect_circle(bg, cv::Mat(10, 10, CV_8U)), InputError);
}

TEST(ScreenCalibration, FileRoundTripAndClearErrors) {
  const fs::path dir = fs::temp_directory_path() / ("handsight_screen_cal_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const KnownScreen k;
  const StereoRig rig = test_rig();
  const ScreenCalibration cal = solve_screen_calibration(rig, {1024, 768}, circles_of(k, rig, 0.2));
  cal.save((dir / "screen.yml").string());
  const ScreenCalibration back = ScreenCalibration::load((dir / "screen.yml").string());
  EXPECT_EQ(back.screen_size, cv::Size(1024, 768));
  EXPECT_EQ(back.image_size, cv::Size(640, 480));
  EXPECT_NEAR(cv::norm(back.map.map(k.at({300, 300})) - cal.map.map(k.at({300, 300}))), 0, 1e-6);
  EXPECT_NEAR(back.plane.d, cal.plane.d, 1e-9);

  auto expect_error = [&](const std::string& content, const std::string& needle) {
    const fs::path p = dir / "bad.yml";
    std::ofstream(p) << content;
    expect_input_error([&] { ScreenCalibration::load(p.string()); }, {needle}, content);
  };
  expect_error("", "empty");
  expect_error("this is { not yaml", "not an OpenCV");
  expect_error("%YAML:1.0\n---\nM1: 3\n", "'plane' is missing");
  // A size too large for an int (here infinite, as a fuzzer found) is the file's error, checked
  // before any cast.
  {
    cal.save((dir / "good.yml").string());
    std::ifstream in(dir / "good.yml");
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string good = ss.str();
    const auto at = good.find("screen_width:");
    ASSERT_NE(at, std::string::npos);
    const auto eol = good.find('\n', at);
    for (const char* v : {".inf", "1e300", "0", "-5"})
      expect_error(good.substr(0, at) + "screen_width: " + std::string(v) + good.substr(eol),
                   "'screen_width' must be a size");
  }
  expect_input_error([&] { ScreenCalibration::load((dir / "nope.yml").string()); }, {"cannot open"});
  fs::remove_all(dir);
}

}  // namespace
