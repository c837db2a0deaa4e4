#include "opencv_glove_chain.hpp"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"

namespace handsight::reference {

OpenCvGloveChain::OpenCvGloveChain(const Palette& palette, int min_area) : min_area_(min_area) {
  palette.validate("OpenCV chain palette");
  for (const PaletteColor& c : palette.colors) {
    const double half = palette.hue_sigmas * c.hue_std;
    Range r;
    if (half >= 180) {
      r.h_lo = 0, r.h_hi = 255;
    } else {
      // HSV_FULL stores round(h * 256 / 360) mod 256.
      r.h_lo = int(std::lround((c.hue_mean - half) * 256.0 / 360.0));
      r.h_hi = int(std::lround((c.hue_mean + half) * 256.0 / 360.0));
      r.h_lo = ((r.h_lo % 256) + 256) % 256;
      r.h_hi = ((r.h_hi % 256) + 256) % 256;
    }
    r.s_lo = int(std::ceil(c.sat_min * 255 - 1e-9)), r.s_hi = int(std::floor(c.sat_max * 255 + 1e-9));
    r.v_lo = int(std::ceil(c.val_min * 255 - 1e-9)), r.v_hi = int(std::floor(c.val_max * 255 + 1e-9));
    ranges_.push_back(r);
  }
}

void OpenCvGloveChain::process(const cv::Mat& bgr, std::vector<ColorBlob>& largest) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw InputError("OpenCV chain: expected a non-empty 8-bit BGR image");
  cv::cvtColor(bgr, hsv_, cv::COLOR_BGR2HSV_FULL);
  largest.assign(ranges_.size(), ColorBlob{});
  for (size_t i = 0; i < ranges_.size(); ++i) {
    const Range& r = ranges_[i];
    ColorBlob& best = largest[i];
    best.color = int(i);
    if (r.h_lo <= r.h_hi) {
      cv::inRange(hsv_, cv::Scalar(r.h_lo, r.s_lo, r.v_lo), cv::Scalar(r.h_hi, r.s_hi, r.v_hi), mask_);
    } else {  // the hue interval crosses 0/360
      cv::inRange(hsv_, cv::Scalar(r.h_lo, r.s_lo, r.v_lo), cv::Scalar(255, r.s_hi, r.v_hi), mask_);
      cv::inRange(hsv_, cv::Scalar(0, r.s_lo, r.v_lo), cv::Scalar(r.h_hi, r.s_hi, r.v_hi), mask2_);
      cv::bitwise_or(mask_, mask2_, mask_);
    }
    const int n = cv::connectedComponentsWithStats(mask_, labels_, stats_, centroids_, 4, CV_32S);
    int best_label = -1, best_area = 0;
    for (int l = 1; l < n; ++l) {
      const int a = stats_.at<int>(l, cv::CC_STAT_AREA);
      if (a > best_area) best_area = a, best_label = l;
    }
    if (best_label < 0 || best_area < min_area_) continue;
    best.area = best_area;
    best.centroid = {centroids_.at<double>(best_label, 0), centroids_.at<double>(best_label, 1)};
    best.bbox = cv::Rect(stats_.at<int>(best_label, cv::CC_STAT_LEFT), stats_.at<int>(best_label, cv::CC_STAT_TOP),
                         stats_.at<int>(best_label, cv::CC_STAT_WIDTH), stats_.at<int>(best_label, cv::CC_STAT_HEIGHT));
    best.touches_edge = best.bbox.x == 0 || best.bbox.y == 0 || best.bbox.x + best.bbox.width == bgr.cols ||
                        best.bbox.y + best.bbox.height == bgr.rows;
  }
}

}  // namespace handsight::reference
