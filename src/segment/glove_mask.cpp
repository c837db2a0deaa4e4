// White-cloth regions at reduced resolution for the glove tracker (see glove_mask.hpp).
#include "handsight/segment/glove_mask.hpp"

#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "handsight/core/downsample.hpp"
#include "handsight/core/error.hpp"

namespace handsight {

GloveMask::GloveMask(GloveMaskConfig c) : cfg_(c) {
  if (cfg_.factor < 1) throw InputError("glove mask: factor must be >= 1");
  if (cfg_.max_saturation <= 0 || cfg_.max_saturation > 1)
    throw InputError("glove mask: max_saturation must be in (0, 1]");
  kernel_ = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
}

void GloveMask::compute(const cv::Mat& bgr, const WhiteBalance* balance) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw InputError("glove mask: needs 8-bit colour frames");
  const int f = cfg_.factor;
  const cv::Size sz(std::max(1, bgr.cols / f), std::max(1, bgr.rows / f));
  if (f == 1) {
    small_ = bgr;
    if (balance && balance->active()) small_ = balance->apply(bgr, balanced_);  // never the caller's frame
  } else {
    box_downsample(bgr, f, small_);  // = cv::resize(INTER_AREA) for the integer factor, faster
    if (balance) balance->apply_in_place(small_);
  }
  raw_.create(sz, CV_8U);
  // max - min < s * max  <=>  (max - min) * 256 < round(s * 256) * max, integer arithmetic.
  const int s256 = static_cast<int>(cfg_.max_saturation * 256 + 0.5), vmin = cfg_.min_value;
  for (int y = 0; y < sz.height; ++y) {
    const uint8_t* p = small_.ptr<uint8_t>(y);
    uint8_t* o = raw_.ptr<uint8_t>(y);
    for (int x = 0; x < sz.width; ++x, p += 3) {
      const int mx = std::max(p[0], std::max(p[1], p[2])), mn = std::min(p[0], std::min(p[1], p[2]));
      o[x] = (mx >= vmin && (mx - mn) * 256 < s256 * mx) ? 255 : 0;
    }
  }
  cv::morphologyEx(raw_, white_, cv::MORPH_CLOSE, kernel_);
  // Grana's block-based BBDT, not the default (Bolelli's Spaghetti): the same labels, but its
  // statistics pass is 2.4x faster here (0.046 against 0.111 ms on a 160x120 sim:glove mask).
  regions_ = cv::connectedComponentsWithStats(white_, labels_, stats_, centroids_, 8, CV_32S, cv::CCL_BBDT) - 1;
}

int GloveMask::area(int label) const {
  return label > 0 && label <= regions_ ? stats_.at<int>(label, cv::CC_STAT_AREA) : 0;
}

cv::Rect GloveMask::bbox(int label) const {
  if (label <= 0 || label > regions_) return {};
  const int f = cfg_.factor;
  return {stats_.at<int>(label, cv::CC_STAT_LEFT) * f, stats_.at<int>(label, cv::CC_STAT_TOP) * f,
          stats_.at<int>(label, cv::CC_STAT_WIDTH) * f, stats_.at<int>(label, cv::CC_STAT_HEIGHT) * f};
}

}  // namespace handsight
