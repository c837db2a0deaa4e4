// Integer-factor box downsampling (see downsample.hpp).
#include "handsight/core/downsample.hpp"

#include <cstdint>
#include <vector>

#include "handsight/core/error.hpp"

namespace handsight {

void box_downsample(const cv::Mat& src, int factor, cv::Mat& dst) {
  if (src.empty() || src.depth() != CV_8U || (src.channels() != 1 && src.channels() != 3))
    throw InputError("box_downsample: expected a non-empty 8-bit 1- or 3-channel image");
  if (factor < 1 || factor > 16)
    throw InputError("box_downsample: factor must be 1..16, got " + std::to_string(factor));
  const int ow = src.cols / factor, oh = src.rows / factor, ch = src.channels();
  if (ow == 0 || oh == 0) throw InputError("box_downsample: the image is smaller than one block");
  dst.create(oh, ow, src.type());
  if (factor == 1) {
    src(cv::Rect(0, 0, ow, oh)).copyTo(dst);
    return;
  }
  const int row_len = ow * factor * ch;  // bytes of a source row that fall in whole blocks
  // Per output row: column sums of the block's f rows, then the f-wide horizontal block sums
  // w[i] = sum_k s[i + k ch] as f shifted contiguous adds (both vectorised by the compiler; at
  // most 16 x 16 x 255 < 2^16), then one pick per output sample.
  thread_local std::vector<uint16_t> sums, wide;
  sums.assign(static_cast<size_t>(row_len) + static_cast<size_t>(factor * ch), 0);
  wide.resize(static_cast<size_t>(row_len));
  const unsigned area = static_cast<unsigned>(factor * factor), half = area / 2;
  int shift = -1;
  for (int b = 0; b < 16; ++b)
    if (area == (1u << b)) shift = b;
  for (int y = 0; y < oh; ++y) {
    // __restrict: uint8_t may alias anything, and without it nothing here is vectorised.
    uint16_t* __restrict s = sums.data();
    const uint8_t* __restrict r0 = src.ptr<uint8_t>(y * factor);
    for (int i = 0; i < row_len; ++i) s[i] = r0[i];
    for (int k = 1; k < factor; ++k) {
      const uint8_t* __restrict r = src.ptr<uint8_t>(y * factor + k);
      for (int i = 0; i < row_len; ++i) s[i] = static_cast<uint16_t>(s[i] + r[i]);
    }
    uint16_t* __restrict w = wide.data();
    for (int i = 0; i < row_len; ++i) w[i] = s[i];
    for (int k = 1; k < factor; ++k) {
      const uint16_t* __restrict sk = s + k * ch;
      for (int i = 0; i < row_len; ++i) w[i] = static_cast<uint16_t>(w[i] + sk[i]);
    }
    uint8_t* __restrict o = dst.ptr<uint8_t>(y);
    auto pick = [&](auto mean) {  // one instantiation per rounding rule
      for (int x = 0; x < ow; ++x)
        for (int c = 0; c < ch; ++c) o[x * ch + c] = static_cast<uint8_t>(mean(w[x * factor * ch + c] + half));
    };
    if (shift >= 0)
      pick([shift](unsigned v) { return v >> shift; });  // a power-of-two block: no division per sample
    else
      pick([area](unsigned v) { return v / area; });
  }
}

}  // namespace handsight
