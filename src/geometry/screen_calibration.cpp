// Screen calibration of an augmented desk (seed 003 §3.3-3.4): circles found by background
// subtraction and circularity, triangulated, SVD plane, 2x4 world -> screen map, YAML file.
#include "handsight/geometry/screen_calibration.hpp"
#include "handsight/core/filestorage_guard.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"
#include "handsight/core/frame.hpp"
#include "handsight/core/fs.hpp"
#include "handsight/geometry/triangulation.hpp"

namespace handsight::geometry {

namespace {
constexpr int kMaxSide = 1 << 16;  ///< largest screen or image side a calibration may name, px
}  // namespace

std::vector<cv::Point2d> screen_circle_layout(cv::Size screen, int n, double margin) {
  if (n < 1) throw InputError("screen circles: need at least 1 circle");
  const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  const int rows = (n + cols - 1) / cols;
  const double x0 = margin * screen.width, x1 = (1 - margin) * screen.width;
  const double y0 = margin * screen.height, y1 = (1 - margin) * screen.height;
  std::vector<cv::Point2d> c;
  for (int i = 0; i < n; ++i) {
    const int row = i / cols, col = i % cols;  // row 0 = bottom (lower left first)
    c.emplace_back(x0 + (x1 - x0) * (cols > 1 ? col / double(cols - 1) : 0.5),
                   y1 - (y1 - y0) * (rows > 1 ? row / double(rows - 1) : 0.5));
  }
  return c;
}

CircleDetection detect_circle(const cv::Mat& background, const cv::Mat& shown, const CircleDetectOptions& o) {
  CircleDetection r;
  if (background.empty() || shown.empty() || background.size() != shown.size() || background.channels() != 1 ||
      shown.channels() != 1)
    throw InputError("circle detector: background and frame must be single-channel images of one size");
  cv::Mat a, b, diff;
  background.convertTo(a, CV_32F);
  shown.convertTo(b, CV_32F);
  cv::absdiff(a, b, diff);
  cv::Mat mask = diff > o.min_difference;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  int best = 0, best_area = 0;
  for (int i = 1; i < n; ++i)
    if (stats.at<int>(i, cv::CC_STAT_AREA) > best_area) best = i, best_area = stats.at<int>(i, cv::CC_STAT_AREA);
  if (best == 0) return r.why = fmt::format("no change of more than {} grey levels", o.min_difference), r;
  r.area = best_area;
  if (best_area < o.min_area) return r.why = fmt::format("largest change is {} px (< {})", best_area, o.min_area), r;
  if (best_area > o.max_area_fraction * static_cast<double>(diff.total()))
    return r.why = fmt::format("largest change is {} px, too large for a circle (scene moved?)", best_area), r;
  const cv::Rect box(stats.at<int>(best, cv::CC_STAT_LEFT), stats.at<int>(best, cv::CC_STAT_TOP),
                     stats.at<int>(best, cv::CC_STAT_WIDTH), stats.at<int>(best, cv::CC_STAT_HEIGHT));
  cv::Mat blob = labels(box) == best;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(blob, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  double perimeter = 0;
  for (const auto& c : contours) perimeter = std::max(perimeter, cv::arcLength(c, true));
  // Pixel area against the boundary through pixel centres: add half a pixel all round.
  perimeter += CV_PI;
  r.circularity = perimeter > 0 ? 4 * CV_PI * best_area / (perimeter * perimeter) : 0;
  if (r.circularity < o.min_circularity)
    return r.why =
               fmt::format("the change is not round (circularity {:.2f} < {:.2f})", r.circularity, o.min_circularity),
           r;
  // Difference-weighted centroid over the blob grown by one pixel (its anti-aliased rim).
  double sw = 0, sx = 0, sy = 0;
  const cv::Rect big = (box + cv::Size(2, 2) - cv::Point(1, 1)) & cv::Rect(0, 0, diff.cols, diff.rows);
  cv::Mat grown_big = cv::Mat::zeros(big.size(), CV_8U);
  blob.copyTo(grown_big(cv::Rect(box.tl() - big.tl(), box.size())));
  cv::dilate(grown_big, grown_big, cv::Mat());
  for (int y = 0; y < big.height; ++y)
    for (int x = 0; x < big.width; ++x) {
      if (!grown_big.at<uchar>(y, x)) continue;
      const double w = diff.at<float>(big.y + y, big.x + x);
      sw += w, sx += w * (big.x + x), sy += w * (big.y + y);
    }
  r.centroid = {sx / sw, sy / sw};
  r.found = true;
  return r;
}

cv::Point3d ScreenCalibration::screen_to_world(const cv::Point2d& s) const {
  cv::Matx33d M(map.A(0, 0), map.A(0, 1), map.A(0, 2), map.A(1, 0), map.A(1, 1), map.A(1, 2), plane.normal[0],
                plane.normal[1], plane.normal[2]);
  const cv::Vec3d rhs(s.x - map.A(0, 3), s.y - map.A(1, 3), -plane.d);
  const cv::Vec3d p = M.solve(rhs, cv::DECOMP_SVD);
  return {p[0], p[1], p[2]};
}

bool ScreenCalibration::is_screen_document(const cv::FileStorage& fs) { return !fs["world_to_screen"].empty(); }

std::string ScreenCalibration::to_yaml(const StereoRig* rig) const {
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "calibration_kind"
     << "handsight desk screen";
  if (rig) rig->write(fs);
  fs << "screen_width" << screen_size.width << "screen_height" << screen_size.height;
  if (!rig) fs << "image_width" << image_size.width << "image_height" << image_size.height;
  fs << "plane" << cv::Mat(cv::Matx14d(plane.normal[0], plane.normal[1], plane.normal[2], plane.d));
  fs << "world_to_screen" << cv::Mat(map.A);
  fs << "residual_px" << residual_px << "plane_rms_mm" << plane_rms_mm;
  fs << "circles"
     << "[";
  for (const auto& c : circles) {
    fs << "{"
       << "index" << c.index << "screen" << std::vector<double>{c.screen.x, c.screen.y} << "found"
       << static_cast<int>(c.found);
    if (c.found)
      fs << "left" << std::vector<double>{c.left.x, c.left.y} << "right" << std::vector<double>{c.right.x, c.right.y}
         << "world" << std::vector<double>{c.world.x, c.world.y, c.world.z} << "screen_residual_px"
         << c.screen_residual_px << "plane_residual_mm" << c.plane_residual_mm;
    else
      fs << "why" << c.why;
    fs << "}";
  }
  fs << "]";
  return fs.releaseAndGetString();
}

void ScreenCalibration::save(const std::string& path, const StereoRig* rig) const {
  write_file_atomic(path, to_yaml(rig));
}

ScreenCalibration ScreenCalibration::from_yaml(const std::string& text, const std::string& what) {
  const cv::FileStorage fs = open_filestorage_text(text, what);
  const cv::FileNode root = fs.root();
  auto number = [&](const char* key) {
    const cv::FileNode n = root[key];
    if (n.empty() || !(n.isInt() || n.isReal()))
      throw InputError(what + ": key '" + key + "' is missing or not a number");
    return static_cast<double>(n);
  };
  auto matrix = [&](const char* key, int rows, int cols) {
    return read_fs_matrix(root, key, rows, cols, what,
                          " (is this a screen calibration from 'handsight calibrate screen'?)");
  };
  ScreenCalibration c;
  const cv::Mat plane = matrix("plane", 1, 4), A = matrix("world_to_screen", 2, 4);
  // Checked as a double before the cast: a huge or infinite value must not reach int.
  auto size = [&](const char* key) {
    const double v = number(key);
    if (!(v >= 1 && v <= kMaxSide))
      throw InputError(fmt::format("{}: key '{}' must be a size of 1 to {} px, got {}", what, key, kMaxSide, v));
    return static_cast<int>(v);
  };
  c.screen_size = {size("screen_width"), size("screen_height")};
  c.image_size = {size("image_width"), size("image_height")};
  const cv::Vec3d n(plane.at<double>(0), plane.at<double>(1), plane.at<double>(2));
  const double len = cv::norm(n);
  if (!(len > 1e-9) || !std::isfinite(len) || !std::isfinite(plane.at<double>(3)))
    throw InputError(what + ": 'plane' has no valid normal");
  c.plane.normal = n / len;
  c.plane.d = plane.at<double>(3) / len;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 4; ++j) {
      c.map.A(i, j) = A.at<double>(i, j);
      if (!std::isfinite(c.map.A(i, j))) throw InputError(what + ": 'world_to_screen' holds a non-finite number");
    }
  if (!root["residual_px"].empty()) c.residual_px = number("residual_px");
  if (!root["plane_rms_mm"].empty()) c.plane_rms_mm = number("plane_rms_mm");
  return c;
}

ScreenCalibration ScreenCalibration::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("screen calibration '" + path + "': cannot open (run 'handsight calibrate screen' first)");
  std::stringstream ss;
  ss << in.rdbuf();
  if (ss.str().empty()) throw InputError("screen calibration '" + path + "': the file is empty");
  return from_yaml(ss.str(), "screen calibration '" + path + "'");
}

ScreenCalibration solve_screen_calibration(const StereoRig& rig, cv::Size screen_size,
                                           std::vector<CircleResult> circles, int min_circles) {
  std::vector<cv::Point3d> world;
  std::vector<cv::Point2d> screen;
  std::string missing;
  const RigTriangulator tri(rig);
  for (auto& c : circles) {
    if (!c.found) {
      missing +=
          fmt::format("\n  circle {} at screen ({:.0f}, {:.0f}): {}", c.index + 1, c.screen.x, c.screen.y, c.why);
      continue;
    }
    c.world = tri.midpoint(c.left, c.right, &c.ray_gap_mm);
    world.push_back(c.world);
    screen.push_back(c.screen);
  }
  if (static_cast<int>(world.size()) < std::max(min_circles, 4))
    throw InputError(fmt::format("screen calibration: only {} of {} circles found (need {}):{}", world.size(),
                                 circles.size(), std::max(min_circles, 4), missing));
  ScreenCalibration cal;
  cal.screen_size = screen_size;
  cal.image_size = rig.left.size;
  cal.plane = fit_plane(world, &cal.plane_rms_mm);
  // The normal points towards the cameras (the left camera centre is the origin).
  if (cal.plane.d < 0) cal.plane.normal = -cal.plane.normal, cal.plane.d = -cal.plane.d;
  cal.map = WorldToScreenMap::fit(world, screen, &cal.residual_px);
  for (auto& c : circles) {
    if (!c.found) continue;
    c.screen_residual_px = cv::norm(cal.map.map(c.world) - c.screen);
    c.plane_residual_mm = cal.plane.signed_distance(c.world);
  }
  cal.circles = std::move(circles);
  return cal;
}

std::vector<CircleResult> capture_screen_circles(Source& src, const StereoRig& rig, cv::Size screen_size,
                                                 const ScreenCaptureOptions& o) {
  if (o.circles < 1 || o.circle_frames < 1 || o.settle_frames < 0 || o.settle_frames >= o.circle_frames)
    throw InputError("screen calibration: need circles >= 1 and 0 <= settle frames < circle frames");
  const std::vector<cv::Point2d> layout = screen_circle_layout(screen_size, o.circles, o.margin);
  const int slots = o.circles + 1;
  std::vector<std::array<cv::Mat, 2>> sum(static_cast<size_t>(slots));
  std::vector<int> count(static_cast<size_t>(slots), 0);
  Frame f;
  cv::Mat gray, grayf;
  for (int64_t i = 0; i < static_cast<int64_t>(slots) * o.circle_frames; ++i) {
    if (o.cancel && *o.cancel)
      throw Cancelled(fmt::format("screen calibration: cancelled after {} of {} frames", i, slots * o.circle_frames));
    if (!src.read(f))
      throw InputError(
          fmt::format("screen calibration: the source ended after {} frames, {} needed ({} circles x {} "
                      "frames + background)",
                      i, slots * o.circle_frames, o.circles, o.circle_frames));
    if (f.right.empty() || f.color.empty()) throw InputError("screen calibration: the source must give stereo frames");
    if (f.color.size() != rig.left.size || f.right.size() != rig.right.size)
      throw InputError(
          fmt::format("screen calibration: the rig is calibrated for {}x{} images but the source gives {}x{}",
                      rig.left.size.width, rig.left.size.height, f.color.cols, f.color.rows));
    const auto slot = static_cast<size_t>(i / o.circle_frames);
    if (i % o.circle_frames < o.settle_frames) continue;
    for (int v = 0; v < 2; ++v) {
      const cv::Mat& img = v == 0 ? f.color : f.right;
      if (img.channels() == 3)
        cv::cvtColor(img, gray, cv::COLOR_BGR2GRAY);
      else
        gray = img;
      gray.convertTo(grayf, CV_32F);
      if (sum[slot][v].empty())
        sum[slot][v] = grayf.clone();
      else
        sum[slot][v] += grayf;
    }
    ++count[slot];
    if (o.on_slot && (i + 1) % o.circle_frames == 0) o.on_slot(static_cast<int>(slot), slots);
  }
  for (size_t s = 0; s < sum.size(); ++s)
    for (auto& m : sum[s]) m /= count[s];
  std::vector<CircleResult> out;
  for (int k = 0; k < o.circles; ++k) {
    CircleResult c;
    c.index = k;
    c.screen = layout[static_cast<size_t>(k)];
    const CircleDetection l = detect_circle(sum[0][0], sum[static_cast<size_t>(k + 1)][0], o.detect);
    const CircleDetection r = detect_circle(sum[0][1], sum[static_cast<size_t>(k + 1)][1], o.detect);
    c.found = l.found && r.found;
    c.left = l.centroid;
    c.right = r.centroid;
    if (!l.found) c.why = "left view: " + l.why;
    if (!r.found) c.why += (c.why.empty() ? "" : "; ") + std::string("right view: ") + r.why;
    out.push_back(c);
  }
  return out;
}

}  // namespace handsight::geometry
