#include "handsight/geometry/chessboard.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"

namespace handsight::geometry {

BoardSpec BoardSpec::parse(const std::string& size, double square_mm) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(size.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X'))
    throw InputError("--board '" + size + "': expected COLSxROWS of inner corners, e.g. 9x6");
  if (w < 2 || h < 2 || w > 100 || h > 100)
    throw InputError("--board '" + size + "': each side needs 2..100 inner corners");
  if (!(square_mm > 0) || !std::isfinite(square_mm))
    throw InputError("--square " + std::to_string(square_mm) + ": must be a positive size in millimetres");
  BoardSpec b;
  b.inner = {w, h};
  b.square_mm = square_mm;
  return b;
}

std::vector<cv::Point3f> BoardSpec::object_points() const {
  std::vector<cv::Point3f> p;
  p.reserve(corner_count());
  for (int j = 0; j < inner.height; ++j)
    for (int i = 0; i < inner.width; ++i)
      p.emplace_back(static_cast<float>(i * square_mm), static_cast<float>(j * square_mm), 0.f);
  return p;
}

std::string BoardSpec::to_string() const {
  char b[64];
  std::snprintf(b, sizeof b, "%dx%d, %.3g mm squares", inner.width, inner.height, square_mm);
  return b;
}

CornerDetector parse_detector(const std::string& name) {
  if (name == "classic") return CornerDetector::Classic;
  if (name == "sb") return CornerDetector::SectorBased;
  throw InputError("--detector '" + name + "': expected classic or sb");
}

double min_corner_spacing(const std::vector<cv::Point2f>& c, cv::Size inner) {
  double best = 1e9;
  for (int j = 0; j < inner.height; ++j)
    for (int i = 0; i < inner.width; ++i) {
      const auto& p = c[j * inner.width + i];
      if (i + 1 < inner.width) best = std::min(best, cv::norm(p - c[j * inner.width + i + 1]));
      if (j + 1 < inner.height) best = std::min(best, cv::norm(p - c[(j + 1) * inner.width + i]));
    }
  return best;
}

namespace {

cv::Mat to_grey(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat g;
  cv::cvtColor(image, g, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return g;
}

bool detect_classic(const cv::Mat& grey, const BoardSpec& board, const DetectOptions& o, BoardDetection& d) {
  std::vector<cv::Point2f> corners;
  const bool found = cv::findChessboardCorners(grey, board.inner, corners,
                                               cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
  d.corners_seen = static_cast<int>(corners.size());
  if (!found) return false;
  // The refinement window must stay inside one square: a third of the smallest corner
  // spacing (measured on the real opencv-doc pairs, 7 px half window is the best where the
  // board is large; 11 px, the samples' choice, crosses neighbouring corners on small boards).
  int half = o.subpix_half_window;
  if (half <= 0) half = std::clamp(static_cast<int>(min_corner_spacing(corners, board.inner) / 3.0), 2, 7);
  cv::cornerSubPix(grey, corners, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-4));
  d.corners = std::move(corners);
  d.subpix_half_window = half;
  return true;
}

}  // namespace

BoardDetection detect_board(const cv::Mat& image, const BoardSpec& board, const DetectOptions& o) {
  if (image.empty()) throw InputError("detect_board: empty image");
  const cv::Mat grey = to_grey(image);
  BoardDetection d;
  bool found = false;
  if (o.detector == CornerDetector::SectorBased) {
    std::vector<cv::Point2f> corners;
    found =
        cv::findChessboardCornersSB(grey, board.inner, corners, cv::CALIB_CB_ACCURACY | cv::CALIB_CB_NORMALIZE_IMAGE);
    if (found) {
      d.corners = std::move(corners);
      d.corners_seen = board.corner_count();
    }
  }
  if (!found) found = detect_classic(grey, board, o, d);
  if (!found) {
    d.found = false;
    if (d.corners_seen > 0)
      d.reason = "too few corners (" + std::to_string(d.corners_seen) + " of " + std::to_string(board.corner_count()) +
                 " seen)";
    else
      d.reason = "board not found";
    return d;
  }
  const cv::Scalar sharp = cv::estimateChessboardSharpness(grey, board.inner, d.corners);
  d.edge_width_px = sharp[0];
  if (o.max_edge_width_px > 0 && d.edge_width_px > o.max_edge_width_px) {
    char b[96];
    std::snprintf(b, sizeof b, "blurred (edge width %.2f px > %.2f)", d.edge_width_px, o.max_edge_width_px);
    d.found = false;
    d.reason = b;
    return d;
  }
  d.found = true;
  return d;
}

cv::Mat annotate_board(const cv::Mat& image, const BoardSpec& board, const BoardDetection& d,
                       const std::string& caption) {
  cv::Mat out;
  if (image.channels() == 1)
    cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
  else
    out = image.clone();
  if (d.found || d.corners.size() == static_cast<size_t>(board.corner_count()))
    cv::drawChessboardCorners(out, board.inner, d.corners, true);
  const std::string text = caption + (d.found ? "" : ": " + d.reason);
  const cv::Scalar colour = d.found ? cv::Scalar(40, 200, 40) : cv::Scalar(40, 40, 230);
  cv::putText(out, text, {8, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(out, text, {8, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.55, colour, 1, cv::LINE_AA);
  return out;
}

}  // namespace handsight::geometry
