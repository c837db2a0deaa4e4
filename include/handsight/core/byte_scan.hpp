#pragma once
// Searching a row of 0 / non-zero bytes (a mask) 16 bytes at a time (SSE2), for the scans that
// walk a mask's open spans: the glove's blob scan and its white regions' statistics.
#include <emmintrin.h>

#include <cstdint>

namespace handsight {

/// The first x' in [x, w) with (row[x'] != 0) == nonzero; w when there is none.
inline int next_byte_where(const uint8_t* row, int x, int w, bool nonzero) {
  const __m128i zero = _mm_setzero_si128();
  for (; x + 16 <= w; x += 16) {
    const unsigned zeros = static_cast<unsigned>(
        _mm_movemask_epi8(_mm_cmpeq_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(row + x)), zero)));
    const unsigned hits = nonzero ? ~zeros & 0xFFFFu : zeros;
    if (hits) return x + __builtin_ctz(hits);
  }
  while (x < w && (row[x] != 0) != nonzero) ++x;
  return x;
}

}  // namespace handsight
