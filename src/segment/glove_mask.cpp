// White-cloth regions at reduced resolution for the glove tracker (see glove_mask.hpp).
#include "handsight/segment/glove_mask.hpp"

#include <immintrin.h>

#include <algorithm>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "handsight/core/byte_scan.hpp"
#include "handsight/core/cpu.hpp"
#include "handsight/core/downsample.hpp"
#include "handsight/core/error.hpp"
#include "pixel_max_min.hpp"

namespace handsight {

namespace {

/// The white test on 16 pixels at p (reads 50 bytes, simd::max_min16) into 16 mask bytes at o:
/// white <=> max >= vmin and max - min < ceil(s256 max / 256), the scalar test's
/// (max - min) 256 < s256 max for integers.
__attribute__((target("ssse3"))) void white16(const uint8_t* p, uint8_t* o, __m128i s256, __m128i vmin) {
  const simd::MaxMin16 mm = simd::max_min16(p);
  const __m128i hi = mm.max, zero = _mm_setzero_si128();
  const __m128i spread = _mm_subs_epu8(hi, mm.min);
  // ceil(s256 max / 256) per pixel, 16 bits (at most 255 x 256 + 255), packed back to bytes.
  const __m128i round = _mm_set1_epi16(255);
  const __m128i t0 = _mm_srli_epi16(_mm_add_epi16(_mm_mullo_epi16(_mm_unpacklo_epi8(hi, zero), s256), round), 8);
  const __m128i t1 = _mm_srli_epi16(_mm_add_epi16(_mm_mullo_epi16(_mm_unpackhi_epi8(hi, zero), s256), round), 8);
  const __m128i limit = _mm_packus_epi16(t0, t1);
  const __m128i below = _mm_xor_si128(_mm_cmpeq_epi8(_mm_subs_epu8(limit, spread), zero), _mm_set1_epi8(-1));
  const __m128i bright = _mm_cmpeq_epi8(_mm_max_epu8(hi, vmin), hi);
  _mm_storeu_si128(reinterpret_cast<__m128i*>(o), _mm_and_si128(below, bright));
}

}  // namespace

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
  // The vector test needs s256 max + 255 in 16 bits and vmin in a byte (above 255 nothing is white).
  const bool simd = cpu_has_ssse3() && s256 <= 256 && vmin <= 255;
  const __m128i s256v = _mm_set1_epi16(static_cast<short>(s256));
  const __m128i vminv = _mm_set1_epi8(static_cast<char>(std::clamp(vmin, 0, 255)));
  for (int y = 0; y < sz.height; ++y) {
    const uint8_t* p = small_.ptr<uint8_t>(y);
    uint8_t* o = raw_.ptr<uint8_t>(y);
    int x = 0;
    if (simd)
      for (; x + 17 <= sz.width; x += 16, p += 48) white16(p, o + x, s256v, vminv);  // reads 50 of 51 bytes
    for (; x < sz.width; ++x, p += 3) {
      const int mx = std::max(p[0], std::max(p[1], p[2])), mn = std::min(p[0], std::min(p[1], p[2]));
      o[x] = (mx >= vmin && (mx - mn) * 256 < s256 * mx) ? 255 : 0;
    }
  }
  cv::morphologyEx(raw_, white_, cv::MORPH_CLOSE, kernel_);
  // Grana's block-based BBDT labels, then the area and box per region from the label rows' runs:
  // OpenCV's statistics pass (centroids in double per pixel, unused here) cost twice the
  // labelling (0.033 against 0.016 ms on a 160x120 sim:glove mask).
  regions_ = cv::connectedComponents(white_, labels_, 8, CV_32S, cv::CCL_BBDT) - 1;
  region_stats();
}

void GloveMask::region_stats() {
  stats_.create(regions_ + 1, cv::CC_STAT_MAX, CV_32S);
  for (int l = 0; l <= regions_; ++l) {
    int* st = stats_.ptr<int>(l);
    st[cv::CC_STAT_LEFT] = st[cv::CC_STAT_TOP] = std::numeric_limits<int>::max();
    st[cv::CC_STAT_WIDTH] = st[cv::CC_STAT_HEIGHT] = -1;  // the right and bottom edge until the end
    st[cv::CC_STAT_AREA] = 0;
  }
  const int w = labels_.cols;
  // A run of white pixels in a row is one region (they touch): its label is its first pixel's,
  // and its ends are found 16 bytes at a time (next_byte_where).
  for (int y = 0; y < labels_.rows; ++y) {
    const int* row = labels_.ptr<int>(y);
    const uint8_t* on = white_.ptr<uint8_t>(y);
    for (int x = next_byte_where(on, 0, w, true); x < w; x = next_byte_where(on, x, w, true)) {
      const int l = row[x], start = x;
      x = next_byte_where(on, x, w, false);
      int* st = stats_.ptr<int>(l);
      st[cv::CC_STAT_AREA] += x - start;
      st[cv::CC_STAT_LEFT] = std::min(st[cv::CC_STAT_LEFT], start);
      st[cv::CC_STAT_WIDTH] = std::max(st[cv::CC_STAT_WIDTH], x - 1);
      st[cv::CC_STAT_TOP] = std::min(st[cv::CC_STAT_TOP], y);
      st[cv::CC_STAT_HEIGHT] = y;  // rows come in order
    }
  }
  for (int l = 1; l <= regions_; ++l) {
    int* st = stats_.ptr<int>(l);
    st[cv::CC_STAT_WIDTH] = st[cv::CC_STAT_WIDTH] - st[cv::CC_STAT_LEFT] + 1;
    st[cv::CC_STAT_HEIGHT] = st[cv::CC_STAT_HEIGHT] - st[cv::CC_STAT_TOP] + 1;
  }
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
