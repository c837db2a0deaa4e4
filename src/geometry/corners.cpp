// The board's corner calibration (see geometry/corners.hpp).
#include "handsight/geometry/corners.hpp"
#include "handsight/core/filestorage_guard.hpp"

#include <cmath>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"

namespace handsight::geometry {

std::vector<cv::Point2d> CornerCalibration::screen_corners(cv::Size s) {
  return {{0, 0}, {double(s.width), 0}, {double(s.width), double(s.height)}, {0, double(s.height)}};
}

CornerCalibration CornerCalibration::solve(cv::Size image_size, cv::Size screen_size,
                                           std::vector<cv::Point2d> image_pts, std::vector<cv::Point2d> screen_pts) {
  if (image_pts.size() != screen_pts.size())
    throw InputError(fmt::format("corners: {} image points but {} screen points", image_pts.size(), screen_pts.size()));
  if (image_pts.size() < 4) throw InputError(fmt::format("corners: {} points marked, need 4", image_pts.size()));
  for (const auto& p : image_pts)
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) throw InputError("corners: a marked point is not a number");
  CornerCalibration c;
  c.image_size = image_size, c.screen_size = screen_size;
  c.image_pts = std::move(image_pts), c.screen_pts = std::move(screen_pts);
  std::vector<cv::Point2f> a(c.image_pts.begin(), c.image_pts.end()), b(c.screen_pts.begin(), c.screen_pts.end());
  // Degenerate: three of the image points on one line (area of the quadrilateral near 0).
  if (std::abs(cv::contourArea(std::vector<cv::Point2f>(a.begin(), a.begin() + 4))) < 16)
    throw InputError("corners: the marked points enclose no area (all at one place or on a line)");
  cv::Mat H;
  if (a.size() == 4)
    H = cv::getPerspectiveTransform(a, b);
  else
    H = cv::findHomography(a, b, cv::RANSAC, 3.0);
  if (H.empty()) throw InputError("corners: no homography fits the marked points");
  H.convertTo(H, CV_64F);
  c.H = cv::Matx33d(H);
  double se = 0;
  for (size_t i = 0; i < c.image_pts.size(); ++i) {
    const cv::Point2d e = c.to_screen(c.image_pts[i]) - c.screen_pts[i];
    se += e.dot(e);
  }
  c.residual_px = std::sqrt(se / double(c.image_pts.size()));
  return c;
}

cv::Point2d CornerCalibration::to_screen(const cv::Point2d& p) const {
  const cv::Vec3d q = H * cv::Vec3d(p.x, p.y, 1);
  return {q[0] / q[2], q[1] / q[2]};
}

void CornerCalibration::save(const std::string& path, const std::function<void(cv::FileStorage&)>& extra) const {
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "kind"
     << "handsight.board_corners";
  fs << "made_by"
     << "handsight calibrate corners";
  fs << "image_width" << image_size.width << "image_height" << image_size.height;
  fs << "screen_width" << screen_size.width << "screen_height" << screen_size.height;
  cv::Mat ip(static_cast<int>(image_pts.size()), 2, CV_64F), sp(static_cast<int>(screen_pts.size()), 2, CV_64F);
  for (size_t i = 0; i < image_pts.size(); ++i) {
    ip.at<double>(int(i), 0) = image_pts[i].x, ip.at<double>(int(i), 1) = image_pts[i].y;
    sp.at<double>(int(i), 0) = screen_pts[i].x, sp.at<double>(int(i), 1) = screen_pts[i].y;
  }
  fs << "image_points" << ip << "screen_points" << sp << "homography" << cv::Mat(H);
  fs << "residual_px" << residual_px;
  if (plane) fs << "plane" << cv::Mat(*plane);
  if (extra) extra(fs);
  write_file_atomic(path, fs.releaseAndGetString());
}

bool CornerCalibration::is_corner_document(const std::string& yaml) {
  return yaml.find("handsight.board_corners") != std::string::npos;
}

namespace {
/// More points than any corner calibration holds (it clicks or finds a handful).
constexpr int64_t kMaxCornerPoints = 10000;

CornerCalibration parse_corners(const std::string& yaml, const std::string& what);
}  // namespace

CornerCalibration CornerCalibration::from_yaml(const std::string& yaml, const std::string& what) {
  try {
    return parse_corners(yaml, what);
  } catch (const cv::Exception& e) {
    throw InputError(what + ": malformed (truncated or not a corner calibration: " + e.msg + ")");
  }
}

namespace {
CornerCalibration parse_corners(const std::string& yaml, const std::string& what) {
  const cv::FileStorage fs = open_filestorage_text(yaml, what);
  std::string kind;
  fs["kind"] >> kind;
  if (kind != "handsight.board_corners")
    throw InputError(what + ": kind is '" + kind +
                     "', expected 'handsight.board_corners' (make one with 'handsight calibrate corners')");
  int iw = 0, ih = 0, sw = 0, sh = 0;
  fs["image_width"] >> iw, fs["image_height"] >> ih, fs["screen_width"] >> sw, fs["screen_height"] >> sh;
  if (iw <= 0 || ih <= 0 || sw <= 0 || sh <= 0)
    throw InputError(what + ": image_width/image_height/screen_width/screen_height are missing or not positive");
  // Matrix sizes are checked before OpenCV allocates: a few bytes declaring 30000 x 30000 asked
  // for 7 GB (fuzz screen_files, CI of session 13).
  cv::Mat ip, sp;
  read_small_matrix(fs["image_points"], ip, 2 * kMaxCornerPoints, what + ": 'image_points'");
  read_small_matrix(fs["screen_points"], sp, 2 * kMaxCornerPoints, what + ": 'screen_points'");
  if (ip.empty() || sp.empty() || ip.cols != 2 || sp.cols != 2 || ip.rows != sp.rows)
    throw InputError(what + ": 'image_points' and 'screen_points' must be N x 2 matrices of the same N");
  ip.convertTo(ip, CV_64F), sp.convertTo(sp, CV_64F);
  std::vector<cv::Point2d> a, b;
  for (int i = 0; i < ip.rows; ++i) {
    a.emplace_back(ip.at<double>(i, 0), ip.at<double>(i, 1));
    b.emplace_back(sp.at<double>(i, 0), sp.at<double>(i, 1));
  }
  CornerCalibration c;
  try {
    c = CornerCalibration::solve({iw, ih}, {sw, sh}, a,
                                 b);  // the homography is recomputed, never trusted from the file
  } catch (const InputError& e) {
    throw InputError(what + ": " + e.what());
  }
  // A file cut short loses its last keys; a hand-edited one may disagree with itself.
  cv::Mat Hf;
  read_small_matrix(fs["homography"], Hf, 9, what + ": 'homography'");
  if (Hf.rows != 3 || Hf.cols != 3 || fs["residual_px"].empty())
    throw InputError(what + ": 'homography' or 'residual_px' is missing (a truncated file?)");
  Hf.convertTo(Hf, CV_64F);
  for (size_t i = 0; i < c.image_pts.size(); ++i) {
    const cv::Vec3d q = cv::Matx33d(Hf) * cv::Vec3d(c.image_pts[i].x, c.image_pts[i].y, 1);
    if (cv::norm(cv::Point2d(q[0] / q[2], q[1] / q[2]) - c.to_screen(c.image_pts[i])) > 0.5)
      throw InputError(what + ": its 'homography' does not match its points (edited by hand? calibrate again)");
  }
  if (!fs["plane"].empty()) {
    cv::Mat p;
    read_small_matrix(fs["plane"], p, 4, what + ": 'plane'");
    if (p.total() != 4) throw InputError(what + ": 'plane' must hold 4 numbers (n.X + d = 0)");
    p.convertTo(p, CV_64F);
    c.plane = cv::Vec4d(p.at<double>(0), p.at<double>(1), p.at<double>(2), p.at<double>(3));
  }
  return c;
}
}  // namespace

CornerCalibration CornerCalibration::load(const std::string& path) {
  return from_yaml(read_file(path), "corner calibration '" + path + "'");
}

}  // namespace handsight::geometry
