#include "glove_test_frames.hpp"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "handsight/sim/glove.hpp"

namespace handsight::reference {

Palette glove_test_palette() {
  Palette p;
  for (const auto& c : sim::default_glove_palette()) {
    double h, s, v;
    bgr_to_hsv(c.bgr[0], c.bgr[1], c.bgr[2], h, s, v);
    p.colors.push_back(PaletteColor{c.name, h, 6.0, 0.35, 1.0, 0.2, 1.0});
  }
  return p;
}

GloveTestFrame draw_glove_test_frame(uint64_t seed, const GloveTestFrameOptions& opt) {
  cv::RNG rng(seed * 0x9E3779B97F4A7C15ull + 1);
  const auto& paints = sim::default_glove_palette();
  const int w = opt.size.width, h = opt.size.height;
  GloveTestFrame f;
  // Background: smooth grey texture with a slight warm tint (saturation < 0.15).
  cv::Mat tex(h / 8 + 1, w / 8 + 1, CV_32F);
  rng.fill(tex, cv::RNG::UNIFORM, 70.0, 190.0);
  cv::resize(tex, tex, opt.size, 0, 0, cv::INTER_CUBIC);
  cv::Mat grey;
  tex.convertTo(grey, CV_8U);
  cv::Mat chans[3] = {grey * 0.92, grey * 0.97, grey};
  cv::merge(chans, 3, f.bgr);
  // Off-palette objects (yellow-green box at hue 90, skin-like ellipse with S < 0.35, violet-blue
  // bar at hue 249): hues between the paints or saturation below the palette floor.
  cv::rectangle(f.bgr, cv::Rect(int(0.05 * w), int(0.75 * h), int(0.12 * w), int(0.15 * h)), cv::Scalar(40, 200, 120),
                cv::FILLED);
  cv::ellipse(f.bgr, cv::Point(int(0.85 * w), int(0.2 * h)), cv::Size(int(0.06 * w), int(0.08 * h)), 20, 0, 360,
              cv::Scalar(150, 170, 205), cv::FILLED, cv::LINE_AA);
  cv::rectangle(f.bgr, cv::Rect(int(0.7 * w), int(0.85 * h), int(0.25 * w), int(0.04 * h)), cv::Scalar(200, 60, 80),
                cv::FILLED);
  if (opt.clutter) {
    // Glove-coloured clutter: small objects (<= 180 px) in a few paint colours.
    for (int i = 0; i < 6; ++i) {
      const auto& paint = paints[size_t(i) % paints.size()];
      const cv::Rect r(int(rng.uniform(0.02, 0.9) * w), int(rng.uniform(0.02, 0.12) * h), rng.uniform(6, 14),
                       rng.uniform(5, 12));
      cv::rectangle(f.bgr, r, cv::Scalar(paint.bgr), cv::FILLED);
      f.clutter.push_back(r);
    }
  }
  // The glove: palm ellipse + five finger capsules, white cloth with soft shading.
  const cv::Point2d c(w * rng.uniform(0.4, 0.6) + opt.hand_offset.x, h * rng.uniform(0.5, 0.62) + opt.hand_offset.y);
  const double s = std::min(w, h) / 480.0 * rng.uniform(0.9, 1.1);
  const double roll = rng.uniform(-0.3, 0.3);
  auto at = [&](double dx, double dy) {
    return cv::Point2d(c.x + s * (dx * std::cos(roll) - dy * std::sin(roll)),
                       c.y + s * (dx * std::sin(roll) + dy * std::cos(roll)));
  };
  const cv::Scalar cloth(238, 240, 242);
  const int lt = opt.antialias ? cv::LINE_AA : cv::LINE_8;
  cv::ellipse(f.bgr, at(0, 0), cv::Size(int(70 * s), int(80 * s)), roll * 180 / CV_PI, 0, 360, cloth, cv::FILLED, lt);
  cv::ellipse(f.bgr, at(0, 95), cv::Size(int(45 * s), int(30 * s)), roll * 180 / CV_PI, 0, 360, cloth, cv::FILLED,
              lt);  // wrist
  const double finger_dx[5] = {-95, -45, -5, 35, 70}, finger_len[5] = {80, 120, 130, 115, 90};
  const double finger_base_y[5] = {10, -70, -78, -72, -55};
  const double finger_angle[5] = {-0.9, -0.15, 0.0, 0.12, 0.35};
  std::vector<cv::Point2d> tips(5);
  for (int k = 0; k < 5; ++k) {
    const double a = finger_angle[k] + rng.uniform(-0.1, 0.1);
    const double len = finger_len[k] * rng.uniform(0.8, 1.0);
    const cv::Point2d base = at(finger_dx[k], finger_base_y[k]);
    const cv::Point2d dir(std::sin(a + roll), -std::cos(a + roll));
    tips[size_t(k)] = base + dir * (len * s);
    cv::line(f.bgr, base, tips[size_t(k)], cloth, std::max(3, int(30 * s)), lt);
  }
  // Patches: 5 finger tips, palm, back-of-hand spot (upper palm), wrist band.
  std::vector<cv::Point2d> centres = {tips[0], tips[1], tips[2], tips[3], tips[4], at(0, 10), at(-25, -40), at(0, 95)};
  const int radii[8] = {13, 13, 13, 12, 11, 20, 12, 16};
  cv::Mat labels = cv::Mat::zeros(opt.size, CV_8U);
  const size_t n = std::min(paints.size(), centres.size());
  f.patch_centroid.assign(paints.size(), cv::Point2d(-1, -1));
  f.patch_area.assign(paints.size(), 0);
  for (size_t i = 0; i < n; ++i) {
    const double shade = rng.uniform(0.85, 1.0);
    const cv::Vec3b& pb = paints[i].bgr;
    const cv::Scalar col(pb[0] * shade, pb[1] * shade, pb[2] * shade);
    const int r = std::max(2, int(radii[i] * s));
    if (i == 7) {  // wrist band: a filled ellipse across the wrist
      cv::ellipse(f.bgr, centres[i], cv::Size(int(38 * s), int(9 * s)), roll * 180 / CV_PI, 0, 360, col, cv::FILLED,
                  lt);
      cv::ellipse(labels, centres[i], cv::Size(int(38 * s), int(9 * s)), roll * 180 / CV_PI, 0, 360,
                  cv::Scalar(double(i + 1)), cv::FILLED, cv::LINE_8);
    } else {
      cv::circle(f.bgr, centres[i], r, col, cv::FILLED, lt);
      cv::circle(labels, centres[i], r, cv::Scalar(double(i + 1)), cv::FILLED, cv::LINE_8);
    }
  }
  for (size_t i = 0; i < n; ++i) {
    const cv::Moments m = cv::moments(labels == int(i + 1), true);
    if (m.m00 <= 0) continue;
    f.patch_centroid[i] = {m.m10 / m.m00, m.m01 / m.m00};
    f.patch_area[i] = int64_t(m.m00);
  }
  if (opt.noise) {
    cv::Mat noise(opt.size, CV_16SC3);
    rng.fill(noise, cv::RNG::NORMAL, 0, 3);
    cv::Mat img16;
    f.bgr.convertTo(img16, CV_16SC3);
    img16 += noise;
    img16.convertTo(f.bgr, CV_8UC3);
  }
  return f;
}

}  // namespace handsight::reference
