#pragma once
// The per-pixel max and min over B, G, R of 16 interleaved BGR pixels in one pass (SSSE3), for
// the white-cloth test (glove_mask.cpp). Bytes 3k of max / min over (p, p+1, p+2) are the
// per-pixel max / min: three 16-byte chunks give pixels 0-5, 6-10 and 11-15 at positions
// 0,3,..,15 / 2,5,..,14 / 1,4,..,13, gathered by one shuffle each. Reads 50 bytes at p (16
// pixels and 2 bytes).
#include <immintrin.h>

#include <cstdint>

namespace handsight::simd {

struct MaxMin16 {
  __m128i max, min;  ///< per pixel, in pixel order
};

__attribute__((target("ssse3"))) inline MaxMin16 max_min16(const uint8_t* p) {
  __m128i mx[3], mn[3];
  for (int c = 0; c < 3; ++c) {
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16 * c));
    const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16 * c + 1));
    const __m128i d = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16 * c + 2));
    mx[c] = _mm_max_epu8(_mm_max_epu8(a, b), d);
    mn[c] = _mm_min_epu8(_mm_min_epu8(a, b), d);
  }
  const __m128i g0 = _mm_setr_epi8(0, 3, 6, 9, 12, 15, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1);
  const __m128i g1 = _mm_setr_epi8(-1, -1, -1, -1, -1, -1, 2, 5, 8, 11, 14, -1, -1, -1, -1, -1);
  const __m128i g2 = _mm_setr_epi8(-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 1, 4, 7, 10, 13);
  return {_mm_or_si128(_mm_or_si128(_mm_shuffle_epi8(mx[0], g0), _mm_shuffle_epi8(mx[1], g1)),
                       _mm_shuffle_epi8(mx[2], g2)),
          _mm_or_si128(_mm_or_si128(_mm_shuffle_epi8(mn[0], g0), _mm_shuffle_epi8(mn[1], g1)),
                       _mm_shuffle_epi8(mn[2], g2))};
}

}  // namespace handsight::simd
