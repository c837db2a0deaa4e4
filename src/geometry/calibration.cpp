#include "handsight/geometry/calibration.hpp"
#include "handsight/core/filestorage_guard.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"
#include "handsight/core/stats.hpp"

namespace handsight::geometry {

namespace {

std::string fmt_px(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f px", v);
  return b;
}

double outlier_limit(const std::vector<double>& errors, double factor, double min_px) {
  return std::max(factor * median(errors), min_px);
}

CameraModel model_from(const cv::Mat& K, const cv::Mat& D, cv::Size size) {
  CameraModel c;
  c.size = size;
  cv::Mat k64, d64;
  K.convertTo(k64, CV_64F);
  D.convertTo(d64, CV_64F);
  c.K = cv::Matx33d(k64.ptr<double>());
  c.dist = {0, 0, 0, 0, 0};
  for (int i = 0; i < std::min<int>(5, static_cast<int>(d64.total())); ++i) c.dist[i] = d64.ptr<double>()[i];
  return c;
}

cv::Mat cv_dist(const CameraModel& c) { return cv::Mat(1, 5, CV_64F, const_cast<double*>(c.dist.val)).clone(); }

cv::FileStorage open_memory_writer(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  const std::string fmt = (ext == ".xml") ? ".xml" : ".yaml";
  return cv::FileStorage(fmt, cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
}

}  // namespace

std::vector<std::string> CameraCalibration::used_names() const {
  std::vector<std::string> n;
  for (const auto& v : views)
    if (v.used) n.push_back(v.name);
  return n;
}

CameraCalibration calibrate_camera(const std::vector<BoardView>& views, cv::Size image_size, const BoardSpec& board,
                                   const CalibrationOptions& o) {
  CameraCalibration out;
  std::vector<int> active;  // indices into views
  for (size_t i = 0; i < views.size(); ++i) {
    ViewReport r;
    r.name = views[i].name;
    r.edge_width_px = views[i].detection.edge_width_px;
    r.used = views[i].detection.found;
    r.reason = views[i].detection.found ? "" : views[i].detection.reason;
    if (r.used) active.push_back(static_cast<int>(i));
    out.views.push_back(r);
  }
  if (static_cast<int>(active.size()) < o.min_views)
    throw InputError("camera calibration: only " + std::to_string(active.size()) + " of " +
                     std::to_string(views.size()) + " views show the whole board (" + board.to_string() +
                     "); at least " + std::to_string(o.min_views) + " are needed");
  const std::vector<cv::Point3f> obj = board.object_points();
  cv::Mat K, D;
  for (int round = 0;; ++round) {
    std::vector<std::vector<cv::Point3f>> objs(active.size(), obj);
    std::vector<std::vector<cv::Point2f>> imgs;
    for (int i : active) imgs.push_back(views[i].detection.corners);
    std::vector<cv::Mat> rvecs, tvecs;
    cv::Mat sd_in, sd_ex, per_view;
    K = cv::Mat();
    D = cv::Mat();
    out.rms_px = cv::calibrateCamera(objs, imgs, image_size, K, D, rvecs, tvecs, sd_in, sd_ex, per_view, o.flags,
                                     cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-9));
    std::vector<double> errs(active.size());
    for (size_t k = 0; k < active.size(); ++k) {
      errs[k] = per_view.at<double>(static_cast<int>(k));
      out.views[active[k]].rms_px = errs[k];
    }
    if (round >= o.outlier_rounds) break;
    const double limit = outlier_limit(errs, o.outlier_factor, o.outlier_min_px);
    std::vector<int> keep;
    for (size_t k = 0; k < active.size(); ++k)
      if (errs[k] <= limit) keep.push_back(active[k]);
    if (keep.size() == active.size() || static_cast<int>(keep.size()) < o.min_views) break;
    for (size_t k = 0; k < active.size(); ++k)
      if (errs[k] > limit) {
        auto& r = out.views[active[k]];
        r.used = false;
        r.reason =
            "outlier: view RMS " + fmt_px(errs[k]) + " > limit " + fmt_px(limit) + " (dropped, calibration rerun)";
      }
    active = keep;
  }
  out.camera = model_from(K, D, image_size);
  return out;
}

cv::Matx33d essential_matrix(const StereoRig& rig) {
  const cv::Vec3d& t = rig.T;
  const cv::Matx33d tx(0, -t[2], t[1], t[2], 0, -t[0], -t[1], t[0], 0);
  return tx * rig.R;
}

cv::Matx33d fundamental_matrix(const StereoRig& rig) {
  cv::Matx33d F = rig.right.K.inv().t() * essential_matrix(rig) * rig.left.K.inv();
  const double s = F(2, 2) != 0 ? F(2, 2) : cv::norm(F);
  return F * (1.0 / s);
}

double epipolar_error(const StereoRig& rig, const cv::Matx33d& F, const std::vector<cv::Point2f>& left,
                      const std::vector<cv::Point2f>& right) {
  if (left.size() != right.size() || left.empty())
    throw InputError("epipolar_error: point lists differ in size or are empty");
  std::vector<cv::Point2f> ul, ur;
  cv::undistortPoints(left, ul, cv::Mat(rig.left.K), cv_dist(rig.left), cv::noArray(), cv::Mat(rig.left.K));
  cv::undistortPoints(right, ur, cv::Mat(rig.right.K), cv_dist(rig.right), cv::noArray(), cv::Mat(rig.right.K));
  std::vector<cv::Vec3f> lines_l, lines_r;  // epilines in the other image
  cv::computeCorrespondEpilines(ul, 1, cv::Mat(F), lines_r);
  cv::computeCorrespondEpilines(ur, 2, cv::Mat(F), lines_l);
  double err = 0;
  for (size_t j = 0; j < ul.size(); ++j)
    err += std::fabs(ul[j].x * lines_l[j][0] + ul[j].y * lines_l[j][1] + lines_l[j][2]) +
           std::fabs(ur[j].x * lines_r[j][0] + ur[j].y * lines_r[j][1] + lines_r[j][2]);
  return err / static_cast<double>(ul.size());
}

Rectification rectify(const StereoRig& rig, double alpha) {
  Rectification r;
  r.size = rig.left.size;
  cv::Mat R1, R2, P1, P2, Q;
  cv::stereoRectify(cv::Mat(rig.left.K), cv_dist(rig.left), cv::Mat(rig.right.K), cv_dist(rig.right), rig.left.size,
                    cv::Mat(rig.R), cv::Mat(rig.T), R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY, alpha, rig.left.size,
                    &r.roi1, &r.roi2);
  r.R1 = cv::Matx33d(R1.ptr<double>());
  r.R2 = cv::Matx33d(R2.ptr<double>());
  r.P1 = cv::Matx34d(P1.ptr<double>());
  r.P2 = cv::Matx34d(P2.ptr<double>());
  r.Q = cv::Matx44d(Q.ptr<double>());
  cv::initUndistortRectifyMap(cv::Mat(rig.left.K), cv_dist(rig.left), R1, P1, rig.left.size, CV_32FC1, r.map1x,
                              r.map1y);
  cv::initUndistortRectifyMap(cv::Mat(rig.right.K), cv_dist(rig.right), R2, P2, rig.left.size, CV_32FC1, r.map2x,
                              r.map2y);
  return r;
}

void rectify_pair(const Rectification& rect, const cv::Mat& left, const cv::Mat& right, cv::Mat& left_out,
                  cv::Mat& right_out) {
  if (left.size() != rect.size || right.size() != rect.size)
    throw InputError("rectify_pair: images must be " + std::to_string(rect.size.width) + "x" +
                     std::to_string(rect.size.height) + " like the calibration");
  cv::remap(left, left_out, rect.map1x, rect.map1y, cv::INTER_LINEAR);
  cv::remap(right, right_out, rect.map2x, rect.map2y, cv::INTER_LINEAR);
}

namespace {

struct StereoRun {
  StereoRig rig;
  cv::Matx33d E, F;
  double rms = 0, epipolar = 0;
  std::vector<double> pair_rms, pair_epi;
};

StereoRun run_stereo(const std::vector<std::vector<cv::Point2f>>& L, const std::vector<std::vector<cv::Point2f>>& R,
                     const std::vector<cv::Point3f>& obj, const CameraModel& left, const CameraModel& right,
                     int flags) {
  std::vector<std::vector<cv::Point3f>> objs(L.size(), obj);
  cv::Mat K1(left.K), K2(right.K), D1 = cv_dist(left), D2 = cv_dist(right);
  K1 = K1.clone();
  K2 = K2.clone();
  cv::Mat Rm, T, E, F, per_view;
  StereoRun run;
  run.rms = cv::stereoCalibrate(objs, L, R, K1, D1, K2, D2, left.size, Rm, T, E, F, per_view, flags,
                                cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-9));
  run.rig.left = model_from(K1, D1, left.size);
  run.rig.right = model_from(K2, D2, left.size);
  run.rig.R = cv::Matx33d(Rm.ptr<double>());
  run.rig.T = cv::Vec3d(T.ptr<double>());
  run.E = cv::Matx33d(E.ptr<double>());
  run.F = cv::Matx33d(F.ptr<double>());
  double err = 0;
  for (size_t i = 0; i < L.size(); ++i) {
    const double el = per_view.at<double>(static_cast<int>(i), 0), er = per_view.at<double>(static_cast<int>(i), 1);
    run.pair_rms.push_back(std::sqrt(0.5 * (el * el + er * er)));
    run.pair_epi.push_back(epipolar_error(run.rig, run.F, L[i], R[i]));
    err += run.pair_epi.back() * static_cast<double>(L[i].size());
  }
  run.epipolar = err / static_cast<double>(L.size() * obj.size());
  return run;
}

}  // namespace

StereoCalibration calibrate_stereo(const std::vector<BoardView>& left, const std::vector<BoardView>& right,
                                   cv::Size image_size, const BoardSpec& board, const StereoCalibrationOptions& o) {
  if (left.size() != right.size())
    throw InputError("stereo calibration: mismatched left/right counts (" + std::to_string(left.size()) + " left, " +
                     std::to_string(right.size()) + " right images)");
  if (left.empty()) throw InputError("stereo calibration: no image pairs given");
  StereoCalibration out;
  // Per camera first (every view that shows the board helps the intrinsics).
  CameraCalibration cl = calibrate_camera(left, image_size, board, o.mono);
  CameraCalibration cr = calibrate_camera(right, image_size, board, o.mono);
  out.left_rms_px = cl.rms_px;
  out.right_rms_px = cr.rms_px;

  std::vector<int> active;
  std::vector<std::vector<cv::Point2f>> Lc(left.size()), Rc(left.size());
  for (size_t i = 0; i < left.size(); ++i) {
    StereoPairReport p;
    p.name = left[i].name + " + " + right[i].name;
    const auto& dl = left[i].detection;
    const auto& dr = right[i].detection;
    if (!dl.found || !dr.found) {
      p.reason = !dl.found ? "left: " + dl.reason : "right: " + dr.reason;
      if (!dl.found && !dr.found) p.reason += "; right: " + dr.reason;
    } else if (!cl.views[i].used) {
      p.reason = "left " + cl.views[i].reason;
    } else if (!cr.views[i].used) {
      p.reason = "right " + cr.views[i].reason;
    } else {
      p.used = true;
      Lc[i] = dl.corners;
      Rc[i] = dr.corners;
      // OpenCV may number a symmetric-looking grid from the opposite corner in one image.
      const cv::Point2f vl = Lc[i].back() - Lc[i].front(), vr = Rc[i].back() - Rc[i].front();
      if (vl.dot(vr) < 0) std::reverse(Rc[i].begin(), Rc[i].end());
      active.push_back(static_cast<int>(i));
    }
    out.pairs.push_back(p);
  }
  auto require_pairs = [&](size_t n) {
    if (static_cast<int>(n) < o.min_pairs)
      throw InputError("stereo calibration: only " + std::to_string(n) + " of " + std::to_string(left.size()) +
                       " pairs show the whole board in both images; at least " + std::to_string(o.min_pairs) +
                       " are needed");
  };
  require_pairs(active.size());
  const std::vector<cv::Point3f> obj = board.object_points();
  StereoRun best;
  for (int round = 0; round < 2; ++round) {
    std::vector<std::vector<cv::Point2f>> L, R;
    for (int i : active) {
      L.push_back(Lc[i]);
      R.push_back(Rc[i]);
    }
    StereoRun fixed = run_stereo(L, R, obj, cl.camera, cr.camera, cv::CALIB_FIX_INTRINSIC);
    StereoRun guess = run_stereo(L, R, obj, cl.camera, cr.camera, cv::CALIB_USE_INTRINSIC_GUESS);
    const bool use_guess = guess.epipolar < fixed.epipolar;
    best = use_guess ? guess : fixed;
    out.recipe = std::string("per-camera calibrateCamera (k1 k2 p1 p2 k3), then stereoCalibrate with ") +
                 (use_guess ? "CALIB_USE_INTRINSIC_GUESS (joint refinement won over fixed intrinsics)"
                            : "CALIB_FIX_INTRINSIC (fixed intrinsics won over joint refinement)");
    for (size_t k = 0; k < active.size(); ++k) {
      out.pairs[active[k]].rms_px = best.pair_rms[k];
      out.pairs[active[k]].epipolar_px = best.pair_epi[k];
    }
    if (round == 1) break;
    const double limit = outlier_limit(best.pair_rms, o.outlier_factor, o.outlier_min_px);
    std::vector<int> keep;
    for (size_t k = 0; k < active.size(); ++k)
      if (best.pair_rms[k] <= limit) keep.push_back(active[k]);
    if (keep.size() == active.size() || static_cast<int>(keep.size()) < o.min_pairs) break;
    for (size_t k = 0; k < active.size(); ++k)
      if (best.pair_rms[k] > limit) {
        out.pairs[active[k]].used = false;
        out.pairs[active[k]].reason =
            "outlier: pair RMS " + fmt_px(best.pair_rms[k]) + " > limit " + fmt_px(limit) + " (dropped, rerun)";
      }
    active = keep;
  }
  out.rig = best.rig;
  out.E = best.E;
  out.F = best.F;
  out.rms_px = best.rms;
  out.epipolar_px = best.epipolar;
  out.rect = rectify(out.rig, 0);
  return out;
}

void write_stereo_calibration(const std::string& path, const StereoCalibration& c) {
  cv::FileStorage fs = open_memory_writer(path);
  c.rig.write(fs);
  fs << "E" << cv::Mat(c.E) << "F" << cv::Mat(c.F);
  fs << "R1" << cv::Mat(c.rect.R1) << "R2" << cv::Mat(c.rect.R2) << "P1" << cv::Mat(c.rect.P1) << "P2"
     << cv::Mat(c.rect.P2) << "Q" << cv::Mat(c.rect.Q);
  fs << "roi1" << c.rect.roi1 << "roi2" << c.rect.roi2;
  fs << "rms_px" << c.rms_px << "epipolar_error_px" << c.epipolar_px;
  fs << "left_rms_px" << c.left_rms_px << "right_rms_px" << c.right_rms_px << "recipe" << c.recipe;
  fs << "pairs"
     << "[";
  for (const auto& p : c.pairs) {
    fs << "{"
       << "name" << p.name << "used" << static_cast<int>(p.used) << "reason" << p.reason << "rms_px" << p.rms_px
       << "epipolar_px" << p.epipolar_px << "}";
  }
  fs << "]";
  c.disparity.write(fs);
  write_file_atomic(path, fs.releaseAndGetString());
}

StereoCalibration read_stereo_calibration(const std::string& path) {
  cv::FileStorage fs = open_filestorage_file(path, "stereo calibration");
  StereoCalibration c;
  const std::string what = "stereo calibration '" + path + "'";
  c.rig = StereoRig::read(fs.root(), what);
  if (c.rig.left.size.width <= 0 || fs["image_width"].empty())
    throw InputError(what + ": key 'image_width'/'image_height' is missing");
  c.E = essential_matrix(c.rig);
  c.F = fundamental_matrix(c.rig);
  if (!fs["rms_px"].empty()) c.rms_px = static_cast<double>(fs["rms_px"]);
  if (!fs["epipolar_error_px"].empty()) c.epipolar_px = static_cast<double>(fs["epipolar_error_px"]);
  if (!fs["recipe"].empty()) c.recipe = static_cast<std::string>(fs["recipe"]);
  for (const auto& n : fs["pairs"]) {
    StereoPairReport p;
    p.name = static_cast<std::string>(n["name"]);
    p.used = static_cast<int>(n["used"]) != 0;
    p.reason = static_cast<std::string>(n["reason"]);
    p.rms_px = static_cast<double>(n["rms_px"]);
    p.epipolar_px = static_cast<double>(n["epipolar_px"]);
    c.pairs.push_back(p);
  }
  if (!fs["disparity"].empty()) c.disparity = DisparityParams::read(fs.root(), what);
  c.rect = rectify(c.rig, 0);
  return c;
}

void write_camera_calibration(const std::string& path, const CameraCalibration& c) {
  cv::FileStorage fs = open_memory_writer(path);
  c.camera.write(fs);
  fs << "avg_reprojection_error" << c.rms_px;
  std::vector<double> per_view;
  for (const auto& v : c.views)
    if (v.used) per_view.push_back(v.rms_px);
  fs << "per_view_reprojection_errors" << cv::Mat(per_view).clone();
  fs << "views"
     << "[";
  for (const auto& v : c.views)
    fs << "{"
       << "name" << v.name << "used" << static_cast<int>(v.used) << "reason" << v.reason << "rms_px" << v.rms_px
       << "edge_width_px" << v.edge_width_px << "}";
  fs << "]";
  write_file_atomic(path, fs.releaseAndGetString());
}

CameraModel read_camera_calibration(const std::string& path) {
  cv::FileStorage fs = open_filestorage_file(path, "camera calibration");
  const std::string what = "camera calibration '" + path + "'";
  if (fs["camera_matrix"].empty()) throw InputError(what + ": key 'camera_matrix' is missing");
  if (fs["distortion_coefficients"].empty()) throw InputError(what + ": key 'distortion_coefficients' is missing");
  return CameraModel::read(fs.root(), "", what);
}

}  // namespace handsight::geometry
