// Seed 004 §3.2 hand segmentation: nearest-depth band, adaptive D_thr by COG, HSV skin.
#include "handsight/segment/depth_band.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace handsight {

bool HandSegmenter::skin_direct(const cv::Vec3b& bgr, const SkinHsv& s) {
  // Seed §3.2.2: RGB -> HSV, H normalised by 360.
  const double b = bgr[0] / 255.0, g = bgr[1] / 255.0, r = bgr[2] / 255.0;
  const double mx = std::max({r, g, b}), mn = std::min({r, g, b}), c = mx - mn;
  double h = 0;
  if (c > 0) {
    if (mx == r)
      h = std::fmod((g - b) / c + 6.0, 6.0);
    else if (mx == g)
      h = (b - r) / c + 2.0;
    else
      h = (r - g) / c + 4.0;
    h *= 60.0;
  }
  const double hn = h / 360.0, sat = mx > 0 ? c / mx : 0.0, v = mx;
  return hn >= s.h_min && hn <= s.h_max && sat >= s.s_min && sat <= s.s_max && v >= s.v_min && v <= s.v_max;
}

HandSegmenter::HandSegmenter(HandSegmentOptions o) : opt_(o), lut_(65536) {
  // The table is indexed by the 5-6-5 bits; each entry judges the cell's centre colour.
  for (int k = 0; k < 65536; ++k) {
    const int r = ((k >> 11) & 31) * 8 + 4, g = ((k >> 5) & 63) * 4 + 2, b = (k & 31) * 8 + 4;
    lut_[static_cast<size_t>(k)] =
        skin_direct(cv::Vec3b(static_cast<uchar>(b), static_cast<uchar>(g), static_cast<uchar>(r)), opt_.skin);
  }
}

bool HandSegmenter::largest_blob(const cv::Mat& bin, cv::Rect roi, HandSegment& out) {
  roi &= cv::Rect(0, 0, bin.cols, bin.rows);
  if (roi.empty()) return false;
  const int n = cv::connectedComponentsWithStats(bin(roi), labels_, stats_, cents_, 8, CV_32S);
  int best = -1, area = 0;
  for (int i = 1; i < n; ++i)
    if (stats_.at<int>(i, cv::CC_STAT_AREA) > area) area = stats_.at<int>(i, cv::CC_STAT_AREA), best = i;
  out.largest_pixels = area;
  if (best < 0 || area < opt_.min_pixels) return false;
  const cv::Rect b(stats_.at<int>(best, cv::CC_STAT_LEFT), stats_.at<int>(best, cv::CC_STAT_TOP),
                   stats_.at<int>(best, cv::CC_STAT_WIDTH), stats_.at<int>(best, cv::CC_STAT_HEIGHT));
  out.box = b + roi.tl();
  if (out.mask.size() != bin.size()) out.mask.create(bin.size(), CV_8U);
  out.mask.setTo(0);
  cv::Mat m = out.mask(out.box);
  const cv::Mat lab = labels_(b);
  for (int y = 0; y < b.height; ++y) {
    const int* l = lab.ptr<int>(y);
    uchar* o = m.ptr<uchar>(y);
    for (int x = 0; x < b.width; ++x) o[x] = l[x] == best ? 255 : 0;
  }
  out.pixels = area;
  out.cog_d = {cents_.at<double>(best, 0) + roi.x, cents_.at<double>(best, 1) + roi.y};
  return true;
}

bool HandSegmenter::segment_color(const cv::Mat& color, HandSegment& out) {
  skin_.create(color.size(), CV_8U);
  double sx = 0, sy = 0, sw = 0;
  for (int y = 0; y < color.rows; ++y) {
    const cv::Vec3b* p = color.ptr<cv::Vec3b>(y);
    uchar* o = skin_.ptr<uchar>(y);
    for (int x = 0; x < color.cols; ++x) {
      const uchar s = lut_[key(p[x])];
      o[x] = s ? 255 : 0;
      if (s) {
        const double w = (p[x][0] + p[x][1] + p[x][2]) / 3.0;  // Fig. 7
        sx += w * x, sy += w * y, sw += w;
      }
    }
  }
  if (!largest_blob(skin_, cv::Rect(0, 0, color.cols, color.rows), out)) return false;
  out.from_color = true;
  if (sw > 0) out.cog_rgb = {sx / sw, sy / sw}, out.has_cog_rgb = true;
  return true;
}

void HandSegmenter::segment(const cv::Mat& depth, const cv::Mat& color, HandSegment& out) {
  out.found = out.from_color = out.has_cog_rgb = false;
  out.pixels = out.largest_pixels = 0;
  out.d_min = out.d_thr = 0;
  const bool has_color = !color.empty() && color.type() == CV_8UC3;
  if (depth.empty() || depth.type() != CV_16UC1) {
    if (has_color) out.found = segment_color(color, out);
    return;
  }
  // D_min from a 10 mm histogram and each bin's smallest reading (one pass).
  hist_.fill(0);
  bin_min_.fill(65535);
  const int lo = opt_.min_depth, hi = opt_.max_depth;
  for (int y = 0; y < depth.rows; ++y) {
    const uint16_t* d = depth.ptr<uint16_t>(y);
    for (int x = 0; x < depth.cols; ++x) {
      const int v = d[x];
      if (v < lo || v > hi) continue;
      const size_t b = std::min<size_t>(static_cast<size_t>(v) / 10, hist_.size() - 1);
      ++hist_[b];
      if (v < bin_min_[b]) bin_min_[b] = static_cast<uint16_t>(v);
    }
  }
  int bin = -1;
  for (size_t i = 0; i < hist_.size(); ++i)
    if (hist_[i] >= opt_.min_near_pixels ||
        (i + 1 < hist_.size() && hist_[i] + hist_[i + 1] >= 2 * opt_.min_near_pixels)) {
      bin = static_cast<int>(i);
      break;
    }
  if (bin < 0) {
    if (has_color && opt_.use_color) out.found = segment_color(color, out);
    return;
  }
  const size_t b0 = static_cast<size_t>(bin);
  const int dmin = std::min(bin_min_[b0], b0 + 1 < bin_min_.size() ? bin_min_[b0 + 1] : uint16_t(65535));
  // The band at the widest threshold; its box bounds the work for the narrower ones.
  band_.create(depth.size(), CV_8U);
  const int hi_max = dmin + opt_.d_thr_max;
  int x0 = depth.cols, y0 = depth.rows, x1 = -1, y1 = -1;
  for (int y = 0; y < depth.rows; ++y) {
    const uint16_t* d = depth.ptr<uint16_t>(y);
    uchar* o = band_.ptr<uchar>(y);
    for (int x = 0; x < depth.cols; ++x) {
      const bool in = d[x] >= dmin && d[x] < hi_max;
      o[x] = in ? 255 : 0;
      if (in) x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  }
  out.d_min = dmin;
  if (x1 < 0) return;
  const cv::Rect roi(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
  // COG_rgb of the skin pixels around the band (Fig. 7), when there is colour.
  if (has_color && opt_.use_color && color.size() == depth.size()) {
    const cv::Rect r2 = (roi + cv::Size(40, 40) - cv::Point(20, 20)) & cv::Rect(0, 0, depth.cols, depth.rows);
    double sx = 0, sy = 0, sw = 0;
    for (int y = r2.y; y < r2.y + r2.height; ++y) {
      const cv::Vec3b* p = color.ptr<cv::Vec3b>(y);
      for (int x = r2.x; x < r2.x + r2.width; ++x)
        if (lut_[key(p[x])]) {
          const double w = (p[x][0] + p[x][1] + p[x][2]) / 3.0;
          sx += w * x, sy += w * y, sw += w;
        }
    }
    if (sw > 0) out.cog_rgb = {sx / sw, sy / sw}, out.has_cog_rgb = true;
  }
  // Widen D_thr until COG_D meets COG_rgb (seed §3.2.2); without colour D_thr = d_thr_min.
  int best_thr = opt_.d_thr_min;
  if (out.has_cog_rgb && opt_.d_thr_max > opt_.d_thr_min) {
    double best_err = 1e18;
    for (int thr = opt_.d_thr_min; thr <= opt_.d_thr_max; thr += std::max(1, opt_.d_thr_step)) {
      double sx = 0, sy = 0;
      int n = 0;
      for (int y = roi.y; y < roi.y + roi.height; ++y) {
        const uint16_t* d = depth.ptr<uint16_t>(y);
        for (int x = roi.x; x < roi.x + roi.width; ++x)
          if (d[x] >= dmin && d[x] < dmin + thr) sx += x, sy += y, ++n;
      }
      if (!n) continue;
      const double err = std::hypot(sx / n - out.cog_rgb.x, sy / n - out.cog_rgb.y);
      if (err < best_err) best_err = err, best_thr = thr;
      if (err <= opt_.cog_tol_px) break;
    }
  }
  out.d_thr = best_thr;
  if (best_thr != opt_.d_thr_max)
    for (int y = roi.y; y < roi.y + roi.height; ++y) {
      const uint16_t* d = depth.ptr<uint16_t>(y);
      uchar* o = band_.ptr<uchar>(y);
      for (int x = roi.x; x < roi.x + roi.width; ++x) o[x] = (d[x] >= dmin && d[x] < dmin + best_thr) ? 255 : 0;
    }
  if (largest_blob(band_, roi, out)) {
    out.found = true;
    return;
  }
  // The hand is not the nearest object (or too small): the colour path.
  if (has_color && opt_.use_color) out.found = segment_color(color, out);
}

}  // namespace handsight
