// Masked row correlation (see patch_match.hpp). With M the 0/1 mask, n = ΣM, per channel c:
//   T'c = M·(Tc − ΣM·Tc / n)                       (zero mean over the mask: ΣT'c = 0)
//   numerator   = Σc Σ T'c · Ic                    (ΣT'c·mean(Ic) vanishes)
//   denominator = sqrt(Σc ΣT'c² · Σc (ΣM·Ic² − (ΣM·Ic)² / n))
// the same as OpenCV's TM_CCOEFF_NORMED with a mask (its documentation's T' and I').
#include "handsight/geometry/patch_match.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "handsight/core/error.hpp"

namespace handsight::geometry {

void MaskedRowMatcher::match(const cv::Mat& strip, const cv::Mat& patch, const cv::Mat& mask, cv::Mat& out) {
  if (patch.empty() || strip.empty() || (patch.type() != CV_8UC1 && patch.type() != CV_8UC3) ||
      strip.type() != patch.type() || strip.rows != patch.rows || strip.cols < patch.cols ||
      mask.type() != CV_8UC1 || mask.size() != patch.size())
    throw InputError("masked row match: needs 8-bit 1- or 3-channel strip and patch of one height, the strip at "
                     "least as wide, and an 8-bit mask of the patch's size");
  const int ch = patch.channels(), w = patch.cols, h = patch.rows, sw = strip.cols;
  const int places = sw - w + 1;
  out.create(1, places, CV_32F);
  out.setTo(0);
  const size_t area = static_cast<size_t>(w) * static_cast<size_t>(h);
  templ_.assign(area * static_cast<size_t>(ch), 0.f);
  weight_.assign(area, 0.f);
  strip_.resize(static_cast<size_t>(sw) * static_cast<size_t>(h) * static_cast<size_t>(ch));
  double n = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (mask.at<uchar>(y, x)) weight_[static_cast<size_t>(y * w + x)] = 1.f, n += 1;
  if (n < 2) return;
  // The template, zero-mean over the mask, one plane per channel; the strip in planes too.
  double tt = 0;
  for (int c = 0; c < ch; ++c) {
    double sum = 0;
    for (int y = 0; y < h; ++y) {
      const uchar* p = patch.ptr<uchar>(y);
      for (int x = 0; x < w; ++x) sum += weight_[static_cast<size_t>(y * w + x)] * p[x * ch + c];
    }
    const double mean = sum / n;
    float* t = templ_.data() + area * static_cast<size_t>(c);
    for (int y = 0; y < h; ++y) {
      const uchar* p = patch.ptr<uchar>(y);
      for (int x = 0; x < w; ++x) {
        const size_t i = static_cast<size_t>(y * w + x);
        const double v = weight_[i] * (p[x * ch + c] - mean);
        t[i] = static_cast<float>(v);
        tt += v * v;
      }
    }
    float* s = strip_.data() + static_cast<size_t>(sw) * static_cast<size_t>(h) * static_cast<size_t>(c);
    for (int y = 0; y < h; ++y) {
      const uchar* p = strip.ptr<uchar>(y);
      for (int x = 0; x < sw; ++x) s[y * sw + x] = p[x * ch + c];
    }
  }
  if (tt <= 0) return;
  // Loops run over the placements innermost (contiguous, no reduction: they vectorise), and
  // only over masked template pixels. The strip's sums are integers (exact: 255² · 41² < 2³¹).
  num_.assign(static_cast<size_t>(places), 0.f);
  var_.assign(static_cast<size_t>(places), 0.0);
  sum_.resize(static_cast<size_t>(places));
  sq_.resize(static_cast<size_t>(places));
  ints_.resize(static_cast<size_t>(sw));
  for (int c = 0; c < ch; ++c) {
    std::fill(sum_.begin(), sum_.end(), 0);
    std::fill(sq_.begin(), sq_.end(), 0);
    const float* t = templ_.data() + area * static_cast<size_t>(c);
    const float* s = strip_.data() + static_cast<size_t>(sw) * static_cast<size_t>(h) * static_cast<size_t>(c);
    float* num = num_.data();
    int32_t* sum = sum_.data();
    int32_t* sq = sq_.data();
    for (int y = 0; y < h; ++y) {
      const float* row = s + y * sw;
      int32_t* irow = ints_.data();
      for (int x = 0; x < sw; ++x) irow[x] = static_cast<int32_t>(row[x]);
      for (int x = 0; x < w; ++x) {
        const size_t i = static_cast<size_t>(y * w + x);
        if (weight_[i] == 0.f) continue;
        const float tv = t[i];
        const float* r = row + x;
        const int32_t* ir = irow + x;
        for (int at = 0; at < places; ++at) {
          num[at] += tv * r[at];
          sum[at] += ir[at];
          sq[at] += ir[at] * ir[at];
        }
      }
    }
    for (int at = 0; at < places; ++at)
      var_[static_cast<size_t>(at)] +=
          static_cast<double>(sq[at]) - static_cast<double>(sum[at]) * static_cast<double>(sum[at]) / n;
  }
  float* score = out.ptr<float>(0);
  for (int at = 0; at < places; ++at) {
    const double den = std::sqrt(tt * var_[static_cast<size_t>(at)]);
    score[at] = den > 1e-9 * tt ? static_cast<float>(num_[static_cast<size_t>(at)] / den) : 0.f;
  }
}

}  // namespace handsight::geometry
