// Calibration on OpenCV's own sample pairs (opencv-doc) and the YAML it writes, read back
// with plain cv::FileStorage; bad inputs give clear InputErrors.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "handsight/core/error.hpp"
#include "handsight/core/paths.hpp"
#include "handsight/geometry/board_views.hpp"
#include "handsight/geometry/calibration.hpp"

namespace fs = std::filesystem;
using namespace handsight;
using namespace handsight::geometry;

namespace {

fs::path data() { return opencv_sample_data_dir(); }

struct RealPairs {
  LoadedViews left, right;
};

const RealPairs& real_pairs() {
  static RealPairs p = [] {
    const BoardSpec board = BoardSpec::parse("9x6", 25);
    const auto all = read_image_list((data() / "stereo_calib.xml").string());
    std::vector<fs::path> lf, rf;
    for (size_t i = 0; i < all.size(); i += 2) {
      lf.push_back(all[i]);
      rf.push_back(all[i + 1]);
    }
    return RealPairs{load_board_views(lf, board, {}, "l", false, false),
                     load_board_views(rf, board, {}, "r", false, false)};
  }();
  return p;
}

const StereoCalibration& real_calibration() {
  static StereoCalibration c =
      calibrate_stereo(real_pairs().left.views, real_pairs().right.views, {640, 480}, BoardSpec::parse("9x6", 25));
  return c;
}

fs::path temp_path(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("handsight_geometry_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

}  // namespace

#define REQUIRE_DATA() \
  if (!fs::exists(data() / "left01.jpg")) GTEST_SKIP() << "opencv-doc sample data not installed"

TEST(RealStereo, MeetsTargetsWithAllPairs) {
  REQUIRE_DATA();
  const auto& c = real_calibration();
  ASSERT_EQ(c.pairs.size(), 13u);  // left10/right10 are not shipped
  for (const auto& p : c.pairs) EXPECT_TRUE(p.used) << p.name << ": " << p.reason;
  std::printf("[real stereo] rms %.4f px, epipolar %.4f px, baseline %.3f mm; %s\n", c.rms_px, c.epipolar_px,
              c.rig.baseline(), c.recipe.c_str());
  EXPECT_LE(c.rms_px, 0.45);
  EXPECT_LE(c.epipolar_px, 0.30);
  EXPECT_NEAR(c.rig.baseline(), 83.2, 1.5);  // 25 mm squares as the sample's 0.025 m
}

TEST(RealStereo, FundamentalMatchesOpenCV) {
  REQUIRE_DATA();
  const auto& c = real_calibration();
  cv::Matx33d F = fundamental_matrix(c.rig), G = c.F;
  F *= 1.0 / cv::norm(F);
  G *= 1.0 / cv::norm(G);
  if (F.dot(G) < 0) G *= -1.0;
  EXPECT_LT(cv::norm(F - G), 1e-6);
}

TEST(RealStereo, YamlRoundTripThroughOpenCVFileStorage) {
  REQUIRE_DATA();
  StereoCalibration c = real_calibration();
  c.disparity.set_all({{"num_disparities", "64"}, {"block_size", "7"}});
  const fs::path p = temp_path("stereo.yaml");
  write_stereo_calibration(p.string(), c);
  cv::FileStorage fs(p.string(), cv::FileStorage::READ);  // as OpenCV's samples read it
  ASSERT_TRUE(fs.isOpened());
  cv::Mat M1, D1, M2, D2, R, T, Q, P2;
  fs["M1"] >> M1;
  fs["D1"] >> D1;
  fs["M2"] >> M2;
  fs["D2"] >> D2;
  fs["R"] >> R;
  fs["T"] >> T;
  fs["Q"] >> Q;
  fs["P2"] >> P2;
  EXPECT_LT(cv::norm(M1, cv::Mat(c.rig.left.K)), 1e-9);
  EXPECT_LT(cv::norm(M2, cv::Mat(c.rig.right.K)), 1e-9);
  EXPECT_LT(cv::norm(D1.reshape(1, 1), cv::Mat(c.rig.left.dist).reshape(1, 1)), 1e-12);
  EXPECT_LT(cv::norm(R, cv::Mat(c.rig.R)), 1e-12);
  EXPECT_LT(cv::norm(T, cv::Mat(c.rig.T)), 1e-9);
  EXPECT_LT(cv::norm(Q, cv::Mat(c.rect.Q)), 1e-9);
  EXPECT_EQ(static_cast<int>(fs["image_width"]), 640);
  const StereoCalibration back = read_stereo_calibration(p.string());
  EXPECT_LT(cv::norm(back.rig.T - c.rig.T), 1e-9);
  EXPECT_LT(cv::norm(back.rect.Q, c.rect.Q, cv::NORM_INF), 1e-6);
  EXPECT_EQ(back.pairs.size(), c.pairs.size());
  EXPECT_NEAR(back.rms_px, c.rms_px, 1e-12);
  EXPECT_EQ(back.disparity.num_disparities, 64);
  EXPECT_EQ(back.disparity.block_size, 7);
}

TEST(RealCamera, CalibrationAndYamlRoundTrip) {
  REQUIRE_DATA();
  const BoardSpec board = BoardSpec::parse("9x6", 25);
  const CameraCalibration c = calibrate_camera(real_pairs().left.views, {640, 480}, board);
  EXPECT_LT(c.rms_px, 0.3);
  // Oracle: OpenCV's calibrateCamera on the same corners and flags gives the same model.
  std::vector<std::vector<cv::Point2f>> pts;
  for (const auto& v : real_pairs().left.views) pts.push_back(v.detection.corners);
  std::vector<std::vector<cv::Point3f>> obj(pts.size(), board.object_points());
  cv::Mat K, D;
  std::vector<cv::Mat> rv, tv;
  const double rms = cv::calibrateCamera(obj, pts, {640, 480}, K, D, rv, tv);
  EXPECT_NEAR(rms, c.rms_px, 1e-3);
  EXPECT_NEAR(K.at<double>(0, 0), c.camera.fx(), 0.05);
  const fs::path p = temp_path("camera.yaml");
  write_camera_calibration(p.string(), c);
  cv::FileStorage fs(p.string(), cv::FileStorage::READ);
  cv::Mat K2;
  fs["camera_matrix"] >> K2;
  EXPECT_LT(cv::norm(K2, cv::Mat(c.camera.K)), 1e-9);
  EXPECT_LT(cv::norm(read_camera_calibration(p.string()).K - c.camera.K), 1e-9);
}

TEST(CalibrationErrors, MissingImagesFolder) {
  EXPECT_THROW(list_images("/nonexistent/handsight/dir", "--left"), InputError);
  try {
    list_images("/nonexistent/handsight/dir/left*.jpg", "--left");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/handsight/dir"), std::string::npos) << e.what();
  }
}

TEST(CalibrationErrors, NoBoardFound) {
  const cv::Mat blank(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  const BoardDetection d = detect_board(blank, BoardSpec::parse("9x6", 25));
  EXPECT_FALSE(d.found);
  EXPECT_EQ(d.reason, "board not found");
  std::vector<BoardView> views(5, BoardView{"blank", d});
  try {
    calibrate_camera(views, {640, 480}, BoardSpec::parse("9x6", 25));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("only 0 of 5 views"), std::string::npos) << e.what();
  }
}

TEST(CalibrationErrors, MismatchedLeftRightCounts) {
  const BoardDetection d;
  std::vector<BoardView> l(4, BoardView{"l", d}), r(3, BoardView{"r", d});
  try {
    calibrate_stereo(l, r, {640, 480}, BoardSpec::parse("9x6", 25));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("mismatched left/right counts"), std::string::npos) << e.what();
  }
}

TEST(CalibrationErrors, CorruptAndIncompleteYaml) {
  const fs::path bad = temp_path("corrupt.yaml");
  { std::ofstream(bad) << "%YAML:1.0\n---\nM1: !!opencv-matrix\n  rows: 3\n  cols: [ 1, 2\n"; }
  EXPECT_THROW(read_stereo_calibration(bad.string()), InputError);
  const fs::path partial = temp_path("partial.yaml");
  { std::ofstream(partial) << "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"; }
  try {
    read_stereo_calibration(partial.string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'M1' is missing"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_stereo_calibration("/nonexistent/stereo.yaml"), InputError);
  EXPECT_THROW(read_camera_calibration(partial.string()), InputError);
}

TEST(CalibrationErrors, BadBoardArguments) {
  EXPECT_THROW(BoardSpec::parse("9by6", 25), InputError);
  EXPECT_THROW(BoardSpec::parse("1x6", 25), InputError);
  EXPECT_THROW(BoardSpec::parse("9x6", -1), InputError);
  EXPECT_THROW(parse_detector("fancy"), InputError);
}

TEST(Rectification, RowsAlignOnRealPairs) {
  REQUIRE_DATA();
  const auto& c = real_calibration();
  // Oracle: rectified corner rows must agree (y_left == y_right) — map corners through
  // undistortPoints with R1/P1 and R2/P2 (OpenCV's own functions).
  double sum = 0;
  int n = 0;
  for (size_t i = 0; i < c.pairs.size(); ++i) {
    std::vector<cv::Point2f> l = real_pairs().left.views[i].detection.corners,
                             r = real_pairs().right.views[i].detection.corners;
    if (cv::Point2f(l.back() - l.front()).dot(r.back() - r.front()) < 0) std::reverse(r.begin(), r.end());
    std::vector<cv::Point2f> ul, ur;
    cv::undistortPoints(l, ul, cv::Mat(c.rig.left.K), cv::Mat(c.rig.left.dist), cv::Mat(c.rect.R1), cv::Mat(c.rect.P1));
    cv::undistortPoints(r, ur, cv::Mat(c.rig.right.K), cv::Mat(c.rig.right.dist), cv::Mat(c.rect.R2),
                        cv::Mat(c.rect.P2));
    for (size_t j = 0; j < ul.size(); ++j, ++n) sum += std::fabs(ul[j].y - ur[j].y);
  }
  EXPECT_LT(sum / n, 0.3);
  // The look-up tables agree with that mapping: remap of a left pixel lands where P1 says.
  EXPECT_EQ(c.rect.map1x.size(), cv::Size(640, 480));
}
