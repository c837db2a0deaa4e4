// Projected screens, their content, seed 003's calibration circles and a front projector.
#include "handsight/sim/engine/projector.hpp"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "random.hpp"

namespace handsight::sim {

cv::Vec3d ScreenPlane::normal(const cv::Point3d& towards) const {
  cv::Vec3d n = cv::normalize(axis_u.cross(axis_v));
  if (n.dot(to_vec(towards) - to_vec(origin)) < 0) n = -n;
  return n;
}

cv::Vec4d ScreenPlane::plane(const cv::Point3d& towards) const {
  const cv::Vec3d n = normal(towards);
  return {n[0], n[1], n[2], -n.dot(to_vec(origin))};
}

double ScreenPlane::distance(const cv::Point3d& X, const cv::Point3d& towards) const {
  return normal(towards).dot(to_vec(X) - to_vec(origin));
}

cv::Point2d ScreenPlane::to_screen(const cv::Point3d& X) const {
  const cv::Vec3d q = to_vec(X) - to_vec(origin);
  const double g11 = axis_u.dot(axis_u), g12 = axis_u.dot(axis_v), g22 = axis_v.dot(axis_v);
  const double b1 = q.dot(axis_u), b2 = q.dot(axis_v), det = g11 * g22 - g12 * g12;
  return {(g22 * b1 - g12 * b2) / det, (g11 * b2 - g12 * b1) / det};
}

std::array<cv::Point3d, 4> ScreenPlane::corners() const {
  const double w = pixels.width, h = pixels.height;
  return {point(0, 0), point(w, 0), point(w, h), point(0, h)};
}

nlohmann::json ScreenPlane::to_json(const cv::Point3d& towards) const {
  const cv::Vec4d p = plane(towards);
  nlohmann::json c = nlohmann::json::array();
  for (const auto& k : corners()) c.push_back(jxyz(k));
  return {{"size", {pixels.width, pixels.height}}, {"plane", {p[0], p[1], p[2], p[3]}}, {"corners3d", c}};
}

void ScreenPlane::write(cv::FileStorage& fs, const std::string& prefix) const {
  const cv::Vec4d p = plane();
  cv::Mat cm(4, 3, CV_64F);
  const auto c = corners();
  for (int i = 0; i < 4; ++i) {
    cm.at<double>(i, 0) = c[i].x;
    cm.at<double>(i, 1) = c[i].y;
    cm.at<double>(i, 2) = c[i].z;
  }
  fs << prefix + "width" << pixels.width << prefix + "height" << pixels.height;
  fs << prefix + "plane" << cv::Mat(p) << prefix + "corners3d" << cm;
  fs << prefix + "origin" << cv::Mat(to_vec(origin)) << prefix + "axis_u" << cv::Mat(axis_u) << prefix + "axis_v"
     << cv::Mat(axis_v);
}

ScreenPlane make_screen(cv::Size pixels, const cv::Point3d& centre, const cv::Vec3d& row_dir, const cv::Vec3d& col_dir,
                        double width_mm, double height_mm) {
  ScreenPlane s;
  s.pixels = pixels;
  s.axis_u = cv::normalize(row_dir) * (width_mm / pixels.width);
  s.axis_v = cv::normalize(col_dir) * (height_mm / pixels.height);
  s.origin = to_point(to_vec(centre) - s.axis_u * (pixels.width / 2.0) - s.axis_v * (pixels.height / 2.0));
  return s;
}

std::array<cv::Point2d, 9> calibration_circles(cv::Size screen, double margin) {
  std::array<cv::Point2d, 9> c;
  const double x0 = margin * screen.width, x1 = (1 - margin) * screen.width;
  const double y0 = margin * screen.height, y1 = (1 - margin) * screen.height;
  for (int i = 0; i < 9; ++i) {
    const int row = i / 3, col = i % 3;  // row 0 = bottom (seed 003 Figure 2: lower left first)
    c[static_cast<size_t>(i)] = {x0 + (x1 - x0) * col / 2.0, y1 - (y1 - y0) * row / 2.0};
  }
  return c;
}

cv::Mat make_screen_content(cv::Size size, uint64_t seed, bool windows) {
  std::mt19937_64 rng(seed * 7919 + 17);
  // Uniform integer in [lo, hi) (the drawing code's ranges are half-open).
  auto uni = [&](int lo, int hi) { return rnd::integer(rng, lo, hi - 1); };
  auto unf = [&](double lo, double hi) { return rnd::uniform(rng, lo, hi); };
  cv::Mat img(size, CV_8UC3);
  // A light desktop gradient.
  for (int y = 0; y < size.height; ++y) {
    auto* row = img.ptr<cv::Vec3b>(y);
    for (int x = 0; x < size.width; ++x) {
      const double t = (x + y) / static_cast<double>(size.width + size.height);
      row[x] = cv::Vec3b(static_cast<uchar>(235 - 25 * t), static_cast<uchar>(225 - 15 * t),
                         static_cast<uchar>(205 + 10 * t));
    }
  }
  if (!windows) return img;
  const double s = size.width / 1024.0;
  // Windows with title bars and lines of "text".
  for (int w = 0; w < 4; ++w) {
    const int ww = static_cast<int>(uni(220, 380) * s), wh = static_cast<int>(uni(150, 280) * s);
    const int wx = uni(0, std::max(1, size.width - ww)), wy = uni(0, std::max(1, size.height - wh));
    const cv::Rect r(wx, wy, ww, wh);
    cv::rectangle(img, r, cv::Scalar(250, 250, 250), cv::FILLED);
    // One draw per statement (see sim/engine/random.hpp), in the order GCC evaluated them.
    const int title_r = uni(40, 120), title_g = uni(90, 170), title_b = uni(120, 220);
    cv::rectangle(img, cv::Rect(wx, wy, ww, static_cast<int>(22 * s)), cv::Scalar(title_b, title_g, title_r),
                  cv::FILLED);
    cv::rectangle(img, r, cv::Scalar(120, 120, 120), 1);
    for (int l = 0; l < 8; ++l) {
      const int ly = wy + static_cast<int>((34 + 16 * l) * s);
      if (ly > wy + wh - 8) break;
      const int lw = static_cast<int>(unf(0.4, 0.9) * (ww - 24 * s));
      cv::line(img, {wx + static_cast<int>(12 * s), ly}, {wx + static_cast<int>(12 * s) + lw, ly},
               cv::Scalar(110, 110, 110), std::max(1, static_cast<int>(3 * s)));
    }
  }
  // A graph drawing (seed 003's application): nodes and edges.
  std::vector<cv::Point> nodes;
  for (int i = 0; i < 7; ++i) {
    const int ny = uni(size.height / 10, size.height * 9 / 10), nx = uni(size.width / 10, size.width * 9 / 10);
    nodes.emplace_back(nx, ny);
  }
  for (size_t i = 0; i < nodes.size(); ++i)
    cv::line(img, nodes[i], nodes[(i * 3 + 1) % nodes.size()], cv::Scalar(90, 60, 40),
             std::max(1, static_cast<int>(2 * s)), cv::LINE_AA);
  for (const auto& n : nodes) {
    cv::circle(img, n, static_cast<int>(14 * s), cv::Scalar(60, 160, 230), cv::FILLED, cv::LINE_AA);
    cv::circle(img, n, static_cast<int>(14 * s), cv::Scalar(40, 80, 120), 1, cv::LINE_AA);
  }
  // Icons down the left edge.
  for (int i = 0; i < 6; ++i) {
    const int c2 = uni(60, 230), c1 = uni(60, 230), c0 = uni(60, 230);
    cv::rectangle(img,
                  cv::Rect(static_cast<int>(16 * s), static_cast<int>((20 + 70 * i) * s), static_cast<int>(44 * s),
                           static_cast<int>(44 * s)),
                  cv::Scalar(c0, c1, c2), cv::FILLED);
  }
  return img;
}

cv::Point3d Projector::hit(const cv::Point2d& uv, const cv::Vec4d& plane) const {
  const cv::Vec3d d_proj((uv.x - lens.K(0, 2)) / lens.K(0, 0), (uv.y - lens.K(1, 2)) / lens.K(1, 1), 1.0);
  const cv::Vec3d d = cam_from_projector.R * d_proj, o = cam_from_projector.t;
  const cv::Vec3d n(plane[0], plane[1], plane[2]);
  const double t = -(n.dot(o) + plane[3]) / n.dot(d);
  return to_point(o + d * t);
}

cv::Point2d Projector::pixel_of(const cv::Point3d& X) const {
  const cv::Point3d p = cam_from_projector.inverse().apply(X);
  return lens.project(p);
}

}  // namespace handsight::sim
