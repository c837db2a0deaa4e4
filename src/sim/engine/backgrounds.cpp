// Photo backdrops and drawn clutter for the simulator scenes.
#include "handsight/sim/engine/backgrounds.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"
#include "handsight/sim/engine/render.hpp"
#include "random.hpp"

namespace handsight::sim {

std::string photo_folder() { return "/usr/share/doc/opencv-doc/examples/data"; }

const std::vector<std::string>& glove_background_photos() {
  static const std::vector<std::string> p{"fruits.jpg",       "baboon.jpg",   "rubberwhale1.png", "graf1.png",
                                          "home.jpg",         "building.jpg", "leuvenA.jpg",      "messi5.jpg",
                                          "left.jpg",         "board.jpg",    "butterfly.jpg",    "squirrel_cls.jpg",
                                          "starry_night.jpg", "aloeL.jpg",    "stuff.jpg",        "smarties.png"};
  return p;
}

const std::vector<std::string>& skin_background_photos() {
  static const std::vector<std::string> p{"rubberwhale1.png", "stuff.jpg", "left.jpg",     "leuvenA.jpg",
                                          "ela_original.jpg", "home.jpg",  "messi5.jpg",   "orange.jpg",
                                          "apple.jpg",        "aloeL.jpg", "building.jpg", "squirrel_cls.jpg"};
  return p;
}

cv::Mat load_photo(const std::string& name) {
  const std::string path = photo_folder() + "/" + name;
  if (!std::filesystem::exists(path))
    throw SourceError("simulator background '" + path + "' not found (install the opencv-doc package)");
  cv::Mat m = cv::imread(path, cv::IMREAD_COLOR);
  if (m.empty()) throw SourceError("simulator background '" + path + "' cannot be decoded");
  return m;
}

cv::Mat photo_backdrop(const cv::Mat& photo, cv::Size size, std::mt19937_64& rng) {
  const double aspect = static_cast<double>(size.width) / size.height;
  const double s = rnd::uniform(rng, 0.6, 1.0);
  int cw = static_cast<int>(photo.cols * s), ch = static_cast<int>(cw / aspect);
  if (ch > photo.rows * s) ch = static_cast<int>(photo.rows * s), cw = static_cast<int>(ch * aspect);
  cw = std::clamp(cw, 8, photo.cols), ch = std::clamp(ch, 8, photo.rows);
  const int x = rnd::integer(rng, 0, photo.cols - cw), y = rnd::integer(rng, 0, photo.rows - ch);
  cv::Mat out;
  cv::resize(photo(cv::Rect(x, y, cw, ch)), out, size, 0, 0, cw > size.width ? cv::INTER_AREA : cv::INTER_LINEAR);
  if (rnd::chance(rng, 0.5)) cv::flip(out, out, 1);
  return out;
}

namespace {
cv::Vec3b perturb(cv::Vec3b bgr, std::mt19937_64& rng, double hue_jitter, double sat_lo, double val_lo) {
  cv::Mat px(1, 1, CV_8UC3, cv::Scalar(bgr[0], bgr[1], bgr[2]));
  cv::cvtColor(px, px, cv::COLOR_BGR2HSV);
  auto& h = px.at<cv::Vec3b>(0, 0);
  h[0] = static_cast<uint8_t>(
      (static_cast<int>(h[0]) + 180 + static_cast<int>(std::lround(rnd::uniform(rng, -hue_jitter, hue_jitter)))) % 180);
  h[1] = static_cast<uint8_t>(std::clamp(h[1] * rnd::uniform(rng, sat_lo, 1.05), 0.0, 255.0));
  h[2] = static_cast<uint8_t>(std::clamp(h[2] * rnd::uniform(rng, val_lo, 1.1), 0.0, 255.0));
  cv::cvtColor(px, px, cv::COLOR_HSV2BGR);
  return px.at<cv::Vec3b>(0, 0);
}

cv::Scalar scalar(cv::Vec3b c, double k = 1.0) {
  return cv::Scalar(std::min(255.0, c[0] * k), std::min(255.0, c[1] * k), std::min(255.0, c[2] * k));
}

// A shaded ellipse: concentric layers from dark rim to a lighter centre.
void shaded_ellipse(cv::Mat& m, cv::Point c, cv::Size axes, double angle, cv::Vec3b col) {
  for (int i = 0; i < 5; ++i) {
    const double f = 1.0 - 0.17 * i;
    cv::ellipse(m, c,
                cv::Size(std::max(1, static_cast<int>(axes.width * f)), std::max(1, static_cast<int>(axes.height * f))),
                angle, 0, 360, scalar(col, 0.78 + 0.07 * i), cv::FILLED, cv::LINE_AA);
  }
}
}  // namespace

void add_colour_clutter(cv::Mat& canvas, const std::vector<cv::Vec3b>& colours, int count, std::mt19937_64& rng,
                        cv::Size grid) {
  if (colours.empty()) return;
  const int W = canvas.cols, H = canvas.rows;
  if (grid.width <= 0 || grid.height <= 0) grid = canvas.size();
  for (int i = 0; i < count; ++i) {
    const cv::Vec3b col = perturb(
        colours[static_cast<size_t>(rnd::integer(rng, 0, static_cast<int>(colours.size()) - 1))], rng, 8, 0.55, 0.6);
    const int r = static_cast<int>(W * rnd::uniform(rng, 0.01, 0.06));
    // y before x: the order GCC gave the two draws when they were a constructor's arguments
    // (unspecified in C++), kept so the frames of earlier measurements stay byte-identical.
    const int gy = rnd::integer(rng, 0, grid.height - 1);
    const int gx = rnd::integer(rng, 0, grid.width - 1);
    // The grid cell's centre on the canvas (exactly gx, gy when the grid is the canvas).
    const cv::Point c(static_cast<int>(std::lround((gx + 0.5) * W / grid.width - 0.5)),
                      static_cast<int>(std::lround((gy + 0.5) * H / grid.height - 0.5)));
    switch (rnd::integer(rng, 0, 3)) {
      case 0: {
        const double angle = rnd::uniform(rng, 0, 180);
        const int minor = static_cast<int>(r * rnd::uniform(rng, 0.4, 1.0));
        shaded_ellipse(canvas, c, {r, minor}, angle, col);
        break;
      }
      case 1: {
        const auto angle = static_cast<float>(rnd::uniform(rng, 0, 180));
        const auto minor = static_cast<float>(2 * r * rnd::uniform(rng, 0.3, 1.0));
        const cv::RotatedRect rr(c, cv::Size2f(static_cast<float>(2 * r), minor), angle);
        cv::Point2f v[4];
        rr.points(v);
        std::vector<cv::Point> poly(v, v + 4);
        cv::fillConvexPoly(canvas, poly, scalar(col), cv::LINE_AA);
        cv::polylines(canvas, poly, true, scalar(col, 0.6), 2, cv::LINE_AA);
        break;
      }
      case 2: {  // an irregular blob
        std::vector<cv::Point> poly;
        const int k = rnd::integer(rng, 5, 9);
        for (int j = 0; j < k; ++j) {
          const double a = 6.283185307179586 * j / k, rr = r * rnd::uniform(rng, 0.5, 1.2);
          poly.emplace_back(c.x + static_cast<int>(rr * std::cos(a)), c.y + static_cast<int>(rr * std::sin(a)));
        }
        cv::fillPoly(canvas, std::vector<std::vector<cv::Point>>{poly}, scalar(col), cv::LINE_AA);
        break;
      }
      default: {  // a stripe (a pen, a cable, a book spine)
        const double a = rnd::uniform(rng, 0, 3.14159);
        const cv::Point d(static_cast<int>(2.5 * r * std::cos(a)), static_cast<int>(2.5 * r * std::sin(a)));
        cv::line(canvas, c - d, c + d, scalar(col), std::max(2, r / 4), cv::LINE_AA);
        break;
      }
    }
  }
}

void draw_wood(cv::Mat& canvas, cv::Rect where, std::mt19937_64& rng) {
  where &= cv::Rect(0, 0, canvas.cols, canvas.rows);
  if (where.empty()) return;
  // Rings around a far-away centre, stretched along the grain, with a wobble; a warm brown.
  const double cx = where.x + rnd::uniform(rng, -2.0, 3.0) * where.width,
               cy = where.y + rnd::uniform(rng, -4.0, -1.0) * where.height;
  const double freq = rnd::uniform(rng, 0.12, 0.3), wob = rnd::uniform(rng, 4, 12), ph = rnd::uniform(rng, 0, 6.28);
  const double light_r = rnd::uniform(rng, 160, 205), light_g = rnd::uniform(rng, 110, 150),
               light_b = rnd::uniform(rng, 60, 100);
  const cv::Vec3d light(light_b, light_g, light_r);
  const cv::Vec3d dark = light * rnd::uniform(rng, 0.5, 0.68);
  const double f2 = rnd::uniform(rng, 0.011, 0.03), ph2 = rnd::uniform(rng, 0, 6.28);
  for (int y = where.y; y < where.y + where.height; ++y) {
    auto* row = canvas.ptr<cv::Vec3b>(y);
    for (int x = where.x; x < where.x + where.width; ++x) {
      const double dx = (x - cx) * 0.25, dy = y - cy;
      const double r = std::sqrt(dx * dx + dy * dy) + wob * std::sin(x * 0.021 + ph) +
                       0.6 * wob * std::sin(x * f2 + y * 0.007 + ph2) + 2.0 * std::sin(x * 0.13 + y * 0.05) +
                       1.2 * std::sin(x * 0.37 + y * 0.11 + ph);
      const double g = 0.5 + 0.5 * std::sin(r * freq);
      const double fibre = 0.06 * std::sin(y * 1.7 + 3.0 * std::sin(x * 0.05));
      const double k = std::clamp(g * g * g + fibre, 0.0, 1.0);
      for (int c = 0; c < 3; ++c) row[x][c] = static_cast<uint8_t>(light[c] * (1 - k) + dark[c] * k);
    }
  }
}

void add_skin_clutter(cv::Mat& canvas, int count, std::mt19937_64& rng) {
  const int W = canvas.cols, H = canvas.rows;
  const auto& tones = skin_tones();
  for (int i = 0; i < count; ++i) {
    const cv::Vec3b col = perturb(
        tones[static_cast<size_t>(rnd::integer(rng, 0, static_cast<int>(tones.size()) - 1))].bgr, rng, 4, 0.8, 0.8);
    const int cy = rnd::integer(rng, 0, H - 1), cx = rnd::integer(rng, 0, W - 1);
    const cv::Point c(cx, cy);
    const int r = static_cast<int>(W * rnd::uniform(rng, 0.02, 0.08));
    if (rnd::chance(rng, 0.3)) {  // a face-like oval with eyes and mouth
      const cv::Size ax(r, static_cast<int>(r * 1.3));
      shaded_ellipse(canvas, c, ax, 0, col);
      const cv::Scalar dark = scalar(col, 0.35);
      cv::circle(canvas, c + cv::Point(-r / 3, -r / 4), std::max(1, r / 9), dark, cv::FILLED, cv::LINE_AA);
      cv::circle(canvas, c + cv::Point(r / 3, -r / 4), std::max(1, r / 9), dark, cv::FILLED, cv::LINE_AA);
      cv::ellipse(canvas, c + cv::Point(0, r / 2), cv::Size(r / 3, std::max(1, r / 10)), 0, 0, 180, scalar(col, 0.6), 2,
                  cv::LINE_AA);
    } else {  // an arm / a skin-tone object
      const double angle = rnd::uniform(rng, 0, 180);
      const int minor = static_cast<int>(r * rnd::uniform(rng, 0.25, 0.8));
      shaded_ellipse(canvas, c, {r, minor}, angle, col);
    }
  }
}

}  // namespace handsight::sim
