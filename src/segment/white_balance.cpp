// Online white balance from a reference white (see white_balance.hpp).
#include "handsight/segment/white_balance.hpp"

#include <algorithm>
#include <cmath>

namespace handsight {

WhiteBalance::WhiteBalance(WhiteBalanceConfig c) : cfg_(c) { set_gains({1, 1, 1}); }

void WhiteBalance::reset() {
  cast_ = {0, 0, 0};
  set_gains({1, 1, 1});
}

void WhiteBalance::set_gains(const cv::Vec3d& g) {
  gains_ = g;
  active_ = g[0] != 1.0 || g[1] != 1.0 || g[2] != 1.0;
  for (int v = 0; v < 256; ++v)
    for (int c = 0; c < 3; ++c)
      table_[static_cast<size_t>(c)][static_cast<size_t>(v)] = cv::saturate_cast<uchar>(v * g[c]);
}

bool WhiteBalance::observe(std::vector<cv::Vec3b>& white) {
  const size_t n = white.size();
  if (n < static_cast<size_t>(std::max(1, cfg_.min_pixels))) return false;
  // The middle half by brightness: clipped highlights and shaded folds say little of the light.
  const auto brightness = [](const cv::Vec3b& p) { return int(p[0]) + int(p[1]) + int(p[2]); };
  const auto by_brightness = [&](const cv::Vec3b& a, const cv::Vec3b& b) { return brightness(a) < brightness(b); };
  const size_t lo = n / 4, hi = n - n / 4;
  std::nth_element(white.begin(), white.begin() + lo, white.end(), by_brightness);
  std::nth_element(white.begin() + lo, white.begin() + hi - 1, white.end(), by_brightness);
  cv::Vec3d mean(0, 0, 0);
  for (size_t i = lo; i < hi; ++i) mean += cv::Vec3d(white[i][0], white[i][1], white[i][2]);
  mean *= 1.0 / static_cast<double>(hi - lo);
  // The raw (uncorrected) colour of the reference, and its cast against its own grey level.
  for (int c = 0; c < 3; ++c) mean[c] = std::max(1.0, mean[c] / gains_[c]);
  const double grey = (mean[0] + mean[1] + mean[2]) / 3.0;
  cv::Vec3d g;
  for (int c = 0; c < 3; ++c) {
    cast_[c] += cfg_.rate * (std::log(grey / mean[c]) - cast_[c]);
    const double e = cast_[c], d = cfg_.dead_band;
    const double k = std::abs(e) <= d ? 0.0 : (e > 0 ? e - d : e + d);
    g[c] = std::exp(std::clamp(k, -cfg_.max_log_gain, cfg_.max_log_gain));
  }
  set_gains(g);
  return true;
}

namespace {
// dst = the three tables applied to src, row by row (dst may be src).
void apply_tables(const std::array<std::array<uint8_t, 256>, 3>& t, const cv::Mat& src, cv::Mat& dst) {
  const uint8_t *tb = t[0].data(), *tg = t[1].data(), *tr = t[2].data();
  for (int y = 0; y < src.rows; ++y) {
    const uint8_t* p = src.ptr<uint8_t>(y);
    uint8_t* o = dst.ptr<uint8_t>(y);
    for (int x = 0; x < src.cols; ++x, p += 3, o += 3) {
      const uint8_t b = tb[p[0]], g = tg[p[1]], r = tr[p[2]];
      o[0] = b, o[1] = g, o[2] = r;
    }
  }
}
}  // namespace

const cv::Mat& WhiteBalance::apply(const cv::Mat& bgr, cv::Mat& out) const {
  if (!active_ || bgr.type() != CV_8UC3) return bgr;
  out.create(bgr.size(), CV_8UC3);  // a view of the right size is written, not reallocated
  apply_tables(table_, bgr, out);
  return out;
}

void WhiteBalance::apply_in_place(cv::Mat& bgr) const {
  if (active_ && bgr.type() == CV_8UC3) apply_tables(table_, bgr, bgr);
}

}  // namespace handsight
