#include "handsight/geometry/camera_model.hpp"

#include <cmath>

#include <opencv2/calib3d.hpp>

#include "handsight/core/error.hpp"
#include "handsight/core/filestorage_guard.hpp"

namespace handsight {


CameraModel CameraModel::from_hfov(cv::Size size, double hfov_deg) {
  CameraModel c;
  c.size = size;
  const double f = 0.5 * size.width / std::tan(0.5 * hfov_deg * CV_PI / 180.0);
  c.K = cv::Matx33d(f, 0, (size.width - 1) * 0.5, 0, f, (size.height - 1) * 0.5, 0, 0, 1);
  return c;
}

cv::Point2d CameraModel::project(const cv::Point3d& p) const {
  // OpenCV's distortion model written out (same as cv::projectPoints with rvec = tvec = 0).
  const double x = p.x / p.z, y = p.y / p.z;
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double k1 = dist[0], k2 = dist[1], p1 = dist[2], p2 = dist[3], k3 = dist[4];
  const double radial = 1 + k1 * r2 + k2 * r4 + k3 * r6;
  const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
  const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
  return {K(0, 0) * xd + K(0, 1) * yd + K(0, 2), K(1, 1) * yd + K(1, 2)};
}

std::vector<cv::Point2d> CameraModel::project(const std::vector<cv::Point3d>& pts) const {
  std::vector<cv::Point2d> out;
  out.reserve(pts.size());
  for (const auto& p : pts) out.push_back(project(p));
  return out;
}

cv::Point3d CameraModel::ray(const cv::Point2d& pixel) const {
  std::vector<cv::Point2d> in{pixel}, out;
  cv::undistortPoints(in, out, cv::Mat(K), cv::Mat(dist));
  return {out[0].x, out[0].y, 1.0};
}

void CameraModel::write(cv::FileStorage& fs, const std::string& prefix) const {
  fs << prefix + "image_width" << size.width << prefix + "image_height" << size.height;
  fs << prefix + "camera_matrix" << cv::Mat(K) << prefix + "distortion_coefficients" << cv::Mat(dist).t();
}

CameraModel CameraModel::read(const cv::FileNode& root, const std::string& prefix, const std::string& what) {
  CameraModel c;
  cv::Mat K, D;
  try {
    read_small_matrix(root[prefix + "camera_matrix"], K, 9, what + ": '" + prefix + "camera_matrix'");
    read_small_matrix(root[prefix + "distortion_coefficients"], D, 16, what + ": '" + prefix + "distortion_coefficients'");
    c.size.width = static_cast<int>(root[prefix + "image_width"]);
    c.size.height = static_cast<int>(root[prefix + "image_height"]);
  } catch (const cv::Exception& e) {
    throw InputError(what + ": malformed camera (" + e.err + ")");
  }
  if (K.rows != 3 || K.cols != 3) throw InputError(what + ": '" + prefix + "camera_matrix' must be a 3x3 matrix");
  if (D.total() < 4 || D.total() > 5)
    throw InputError(what + ": '" + prefix + "distortion_coefficients' must hold 4 or 5 numbers");
  K.convertTo(K, CV_64F);
  D.convertTo(D, CV_64F);
  c.K = cv::Matx33d(K.ptr<double>());
  for (size_t i = 0; i < D.total(); ++i) c.dist[static_cast<int>(i)] = D.ptr<double>()[i];
  return c;
}

cv::Point3d StereoRig::to_right(const cv::Point3d& p) const {
  const cv::Vec3d v = R * cv::Vec3d(p.x, p.y, p.z) + T;
  return {v[0], v[1], v[2]};
}

void StereoRig::write(cv::FileStorage& fs) const {
  fs << "image_width" << left.size.width << "image_height" << left.size.height;
  fs << "M1" << cv::Mat(left.K) << "D1" << cv::Mat(left.dist).t();
  fs << "M2" << cv::Mat(right.K) << "D2" << cv::Mat(right.dist).t();
  fs << "R" << cv::Mat(R) << "T" << cv::Mat(T);
}

cv::Mat read_fs_matrix(const cv::FileNode& root, const char* key, int rows, int cols, const std::string& what,
                       const std::string& hint) {
  cv::Mat m;
  try {
    read_small_matrix(root[key], m, static_cast<int64_t>(rows) * cols, what + ": key '" + key + "'");
  } catch (const cv::Exception& e) {
    throw InputError(what + ": key '" + key + "' malformed (" + e.err + ")");
  }
  if (m.empty()) throw InputError(what + ": key '" + key + "' is missing" + hint);
  if (static_cast<int>(m.total()) != rows * cols) throw InputError(what + ": key '" + key + "' has the wrong size");
  m.convertTo(m, CV_64F);
  return m.reshape(1, rows);
}

StereoRig StereoRig::read(const SourceCalibration& calibration, const std::string& what) {
  cv::FileStorage fs = calibration.open();
  return read(fs.root(), what);
}

StereoRig StereoRig::read(const cv::FileNode& root, const std::string& what) {
  StereoRig r;
  auto mat = [&](const char* key, int rows, int cols) { return read_fs_matrix(root, key, rows, cols, what); };
  cv::Mat M1 = mat("M1", 3, 3), M2 = mat("M2", 3, 3), R = mat("R", 3, 3), T = mat("T", 3, 1);
  r.left.K = cv::Matx33d(M1.ptr<double>());
  r.right.K = cv::Matx33d(M2.ptr<double>());
  for (auto [key, cam] : {std::pair{"D1", &r.left}, std::pair{"D2", &r.right}}) {
    cv::Mat D;
    try {
      read_small_matrix(root[key], D, 16, what + ": key '" + std::string(key) + "'");
    } catch (const cv::Exception& e) {
      // fuzz/calibration.cpp crash-17e825c1: a matrix with a bad "dt" escaped as cv::Exception.
      throw InputError(what + ": key '" + std::string(key) + "' malformed (" + e.err + ")");
    }
    if (D.total() < 4 || D.total() > 5)
      throw InputError(what + ": key '" + std::string(key) + "' must hold 4 or 5 numbers");
    D.convertTo(D, CV_64F);
    cam->dist = {0, 0, 0, 0, 0};
    for (size_t i = 0; i < D.total(); ++i) cam->dist[static_cast<int>(i)] = D.ptr<double>()[i];
  }
  r.R = cv::Matx33d(R.ptr<double>());
  r.T = cv::Vec3d(T.ptr<double>());
  // The image size, when given, is two integers of at most 16384 (a file whose size read as
  // 10^12 pixels made the rectification ask for 4 TB: fuzz calibration crash-326ca55d).
  const cv::FileNode wn = root["image_width"], hn = root["image_height"];
  if (!wn.empty() || !hn.empty()) {
    if (!wn.isInt() || !hn.isInt())
      throw InputError(what + ": 'image_width' and 'image_height' must both be integers");
    const int w = static_cast<int>(wn), h = static_cast<int>(hn);
    if (w < 1 || h < 1 || w > 16384 || h > 16384)
      throw InputError(what + ": image size " + std::to_string(w) + "x" + std::to_string(h) +
                       " is out of range (1..16384 each)");
    r.left.size = r.right.size = {w, h};
  }
  return r;
}

}  // namespace handsight
