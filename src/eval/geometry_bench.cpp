#include "geometry_bench.hpp"

#include <chrono>
#include <filesystem>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "disparity_eval.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/paths.hpp"
#include "handsight/geometry/board_views.hpp"
#include "handsight/geometry/calibration.hpp"

namespace fs = std::filesystem;

namespace handsight {

namespace {

double ms_since(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count();
}

/// OpenCV samples/cpp/stereo_calib.cpp, written out: findChessboardCorners at scale 1 then 2,
/// cornerSubPix 11x11, initCameraMatrix2D, stereoCalibrate with the sample's flags, and its
/// epipolar check.
nlohmann::json opencv_sample_recipe(const std::vector<fs::path>& lf, const std::vector<fs::path>& rf, cv::Size board,
                                    float square) {
  std::vector<std::vector<cv::Point2f>> pts[2];
  cv::Size size;
  int good = 0;
  for (size_t i = 0; i < lf.size(); ++i) {
    std::vector<cv::Point2f> c[2];
    bool ok = true;
    for (int k = 0; k < 2 && ok; ++k) {
      cv::Mat img = cv::imread((k == 0 ? lf[i] : rf[i]).string(), cv::IMREAD_GRAYSCALE);
      if (img.empty()) throw InputError("stereo_calib bench: cannot read '" + (k == 0 ? lf[i] : rf[i]).string() + "'");
      size = img.size();
      bool found = false;
      for (int scale = 1; scale <= 2 && !found; ++scale) {
        cv::Mat timg = img;
        if (scale > 1) cv::resize(img, timg, cv::Size(), scale, scale, cv::INTER_LINEAR_EXACT);
        found =
            cv::findChessboardCorners(timg, board, c[k], cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
        if (found && scale > 1)
          for (auto& p : c[k]) p *= 1.f / scale;
      }
      if (!found) {
        ok = false;
        break;
      }
      cv::cornerSubPix(img, c[k], cv::Size(11, 11), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
    }
    if (!ok) continue;
    pts[0].push_back(c[0]);
    pts[1].push_back(c[1]);
    ++good;
  }
  std::vector<cv::Point3f> obj;
  for (int j = 0; j < board.height; ++j)
    for (int i = 0; i < board.width; ++i) obj.emplace_back(i * square, j * square, 0.f);
  std::vector<std::vector<cv::Point3f>> objs(good, obj);
  cv::Mat K[2], D[2], R, T, E, F;
  K[0] = cv::initCameraMatrix2D(objs, pts[0], size, 0);
  K[1] = cv::initCameraMatrix2D(objs, pts[1], size, 0);
  const double rms =
      cv::stereoCalibrate(objs, pts[0], pts[1], K[0], D[0], K[1], D[1], size, R, T, E, F,
                          cv::CALIB_FIX_ASPECT_RATIO + cv::CALIB_ZERO_TANGENT_DIST + cv::CALIB_USE_INTRINSIC_GUESS +
                              cv::CALIB_SAME_FOCAL_LENGTH + cv::CALIB_RATIONAL_MODEL + cv::CALIB_FIX_K3 +
                              cv::CALIB_FIX_K4 + cv::CALIB_FIX_K5,
                          cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-5));
  double err = 0;
  int npoints = 0;
  for (int i = 0; i < good; ++i) {
    std::vector<cv::Point2f> u[2];
    std::vector<cv::Vec3f> lines[2];
    for (int k = 0; k < 2; ++k) {
      cv::undistortPoints(pts[k][i], u[k], K[k], D[k], cv::Mat(), K[k]);
      cv::computeCorrespondEpilines(u[k], k + 1, F, lines[k]);
    }
    for (size_t j = 0; j < u[0].size(); ++j)
      err += std::fabs(u[0][j].x * lines[1][j][0] + u[0][j].y * lines[1][j][1] + lines[1][j][2]) +
             std::fabs(u[1][j].x * lines[0][j][0] + u[1][j].y * lines[0][j][1] + lines[0][j][2]);
    npoints += static_cast<int>(u[0].size());
  }
  return {{"stereo_rms_px", rms}, {"epipolar_error_px", err / npoints}, {"pairs_used", good}};
}

}  // namespace

nlohmann::json bench_stereo_calib(const RunOptions& o) {
  const fs::path dir = o.source.empty() ? fs::path(opencv_sample_data_dir()) : fs::path(o.source);
  const auto all = geometry::read_image_list((dir / "stereo_calib.xml").string());
  std::vector<fs::path> lf, rf;
  for (size_t i = 0; i + 1 < all.size(); i += 2) {
    lf.push_back(all[i]);
    rf.push_back(all[i + 1]);
  }
  const geometry::BoardSpec board = geometry::BoardSpec::parse(o.get("board", "9x6"), std::stod(o.get("square", "25")));
  geometry::DetectOptions det;
  det.detector = geometry::parse_detector(o.get("detector", "classic"));
  const auto t0 = std::chrono::steady_clock::now();
  auto L = geometry::load_board_views(lf, board, det, "left corners", o.progress, false);
  auto R = geometry::load_board_views(rf, board, det, "right corners", o.progress, false);
  const double detect_ms = ms_since(t0);
  const auto t1 = std::chrono::steady_clock::now();
  const auto c = geometry::calibrate_stereo(L.views, R.views, L.size, board);
  const double calib_ms = ms_since(t1);
  const auto t2 = std::chrono::steady_clock::now();
  nlohmann::json sample = opencv_sample_recipe(lf, rf, board.inner, static_cast<float>(board.square_mm));
  sample["ms"] = ms_since(t2);
  nlohmann::json out = geometry::stereo_report_json(c);
  out["detect_ms"] = detect_ms;
  out["calibrate_ms"] = calib_ms;
  out["opencv_stereo_calib_sample"] = sample;
  return out;
}

}  // namespace handsight
