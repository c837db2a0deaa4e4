// Integer-factor box downsampling (see downsample.hpp).
#include "handsight/core/downsample.hpp"

#include <immintrin.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "handsight/core/cpu.hpp"
#include "handsight/core/error.hpp"

namespace handsight {

namespace {

/// s[i] + s[i+3] + s[i+6] + s[i+9] for the 16 lanes at s (a lambda would not inherit the target).
__attribute__((target("avx2"))) inline __m256i wide4(const uint16_t* s) {
  const __m256i a = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s));
  const __m256i b = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s + 3));
  const __m256i c = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s + 6));
  const __m256i d = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s + 9));
  return _mm256_add_epi16(_mm256_add_epi16(a, b), _mm256_add_epi16(c, d));
}

/// Factor 4 on BGR (the glove tracker's 640x480 -> 160x120, every frame) with AVX2. Per output
/// row: s = the sum of the block's 4 rows (16 bits), then per 4 output pixels (48 sums) the
/// 4-wide sums w[i] = s[i] + s[i+3] + s[i+6] + s[i+9] at the two 16-lane windows that hold the
/// 12 wanted ones (w[0..2], w[12..14] | w[24..26], w[36..38]), rounded, packed to bytes and
/// gathered by one shuffle per 128-bit half. Exactly the generic path's (sum + 8) >> 4.
__attribute__((target("avx2"))) void downsample4_bgr_avx2(const cv::Mat& src, cv::Mat& dst,
                                                          std::vector<uint16_t>& sums) {
  const int ow = dst.cols, oh = dst.rows, row_len = ow * 12;
  sums.assign(static_cast<size_t>(row_len) + 32, 0);  // + the windows' overrun (zeros)
  // SIMD blocks whose 16-byte store stays inside the row: 3 x + 16 <= 3 ow for the last x.
  const int blocks = ow >= 2 ? (ow - 2) / 4 : 0;
  // Window 0 holds w[0..15]: bytes 0-2 (pixel 0) and, after the pack, w[12..14] at lane 1's
  // 4-6; window 1 holds w[24..39]: w[24..26] at 0-2 and w[36..38] at lane 1's 4-6. packus puts
  // window 0's lane 0 at bytes 0-7 and window 1's at 8-15 of each 128-bit half.
  const __m128i pick_lo = _mm_setr_epi8(0, 1, 2, -1, -1, -1, 8, 9, 10, -1, -1, -1, -1, -1, -1, -1);
  const __m128i pick_hi = _mm_setr_epi8(-1, -1, -1, 4, 5, 6, -1, -1, -1, 12, 13, 14, -1, -1, -1, -1);
  const __m256i round = _mm256_set1_epi16(8);
  for (int y = 0; y < oh; ++y) {
    const uint8_t* r0 = src.ptr<uint8_t>(4 * y);
    const uint8_t* r1 = src.ptr<uint8_t>(4 * y + 1);
    const uint8_t* r2 = src.ptr<uint8_t>(4 * y + 2);
    const uint8_t* r3 = src.ptr<uint8_t>(4 * y + 3);
    uint16_t* s = sums.data();
    int i = 0;
    const bool prefetch = y + 1 < oh;
    const size_t step = src.step[0];
    for (; i + 16 <= row_len; i += 16) {
      if (prefetch && (i & 63) == 0)  // the next output row's 4 source rows (4 streams at once)
        for (int k = 0; k < 4; ++k) _mm_prefetch(reinterpret_cast<const char*>(r0 + (4 + k) * step + i), _MM_HINT_T0);
      const __m256i a = _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(r0 + i)));
      const __m256i b = _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(r1 + i)));
      const __m256i c = _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(r2 + i)));
      const __m256i d = _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(r3 + i)));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(s + i),
                          _mm256_add_epi16(_mm256_add_epi16(a, b), _mm256_add_epi16(c, d)));
    }
    for (; i < row_len; ++i) s[i] = static_cast<uint16_t>(r0[i] + r1[i] + r2[i] + r3[i]);
    uint8_t* o = dst.ptr<uint8_t>(y);
    int x = 0;
    for (int k = 0; k < blocks; ++k, x += 4) {
      const __m256i w0 = _mm256_srli_epi16(_mm256_add_epi16(wide4(s + 12 * x), round), 4);
      const __m256i w1 = _mm256_srli_epi16(_mm256_add_epi16(wide4(s + 12 * x + 24), round), 4);
      const __m256i packed = _mm256_packus_epi16(w0, w1);
      const __m128i out = _mm_or_si128(_mm_shuffle_epi8(_mm256_castsi256_si128(packed), pick_lo),
                                       _mm_shuffle_epi8(_mm256_extracti128_si256(packed, 1), pick_hi));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(o + 3 * x), out);  // 12 bytes + 4 the next block rewrites
    }
    for (; x < ow; ++x)
      for (int c = 0; c < 3; ++c) {
        const int at = 12 * x + c;
        o[3 * x + c] = static_cast<uint8_t>((s[at] + s[at + 3] + s[at + 6] + s[at + 9] + 8) >> 4);
      }
  }
}

}  // namespace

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
  if (factor == 4 && ch == 3 && cpu_has_avx2()) {
    thread_local std::vector<uint16_t> sums4;
    return downsample4_bgr_avx2(src, dst, sums4);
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

void nearest_upsample(const cv::Mat& src, int factor, cv::Mat& dst) {
  if (src.empty() || src.type() != CV_8UC1)
    throw InputError("nearest_upsample: expected a non-empty 8-bit 1-channel image");
  if (factor < 1 || factor > 16)
    throw InputError("nearest_upsample: factor must be 1..16, got " + std::to_string(factor));
  dst.create(src.rows * factor, src.cols * factor, CV_8UC1);
  const int w = src.cols, ow = w * factor;
  for (int y = 0; y < src.rows; ++y) {
    const uint8_t* s = src.ptr<uint8_t>(y);
    uint8_t* o = dst.ptr<uint8_t>(y * factor);
    if (factor == 4) {
      for (int x = 0; x < w; ++x) {
        const uint32_t v = s[x] * 0x01010101u;  // the byte four times
        std::memcpy(o + 4 * x, &v, 4);
      }
    } else {
      for (int x = 0; x < w; ++x) std::memset(o + x * factor, s[x], static_cast<size_t>(factor));
    }
    for (int k = 1; k < factor; ++k) std::memcpy(dst.ptr<uint8_t>(y * factor + k), o, static_cast<size_t>(ow));
  }
}

}  // namespace handsight
