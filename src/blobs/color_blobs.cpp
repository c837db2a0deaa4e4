#include "handsight/blobs/color_blobs.hpp"
#include "handsight/core/byte_scan.hpp"

#include <algorithm>
#include <cstring>

#include <emmintrin.h>  // SSE2 (baseline x86-64): the background pre-filter

#include "handsight/core/error.hpp"

namespace handsight {

ColorBlobExtractor::ColorBlobExtractor(const ColorLut& lut, ColorBlobsConfig cfg) : lut_(&lut), cfg_(cfg) {
  prev_.reserve(1024);
  cur_.reserve(1024);
  comps_.reserve(8192);
}

int ColorBlobExtractor::find(int a) {
  int r = a;
  while (comps_[size_t(r)].parent != r) r = comps_[size_t(r)].parent;
  while (comps_[size_t(a)].parent != r) {  // path compression
    const int next = comps_[size_t(a)].parent;
    comps_[size_t(a)].parent = r;
    a = next;
  }
  return r;
}

void ColorBlobExtractor::unite(int a, int b) {
  a = find(a);
  b = find(b);
  if (a == b) return;
  if (b < a) std::swap(a, b);  // the lower number survives (seed §3.3.1)
  Comp& ca = comps_[size_t(a)];
  const Comp& cb = comps_[size_t(b)];
  ca.area += cb.area;
  ca.sum_x += cb.sum_x;
  ca.sum_y += cb.sum_y;
  ca.sum_xx += cb.sum_xx;
  ca.sum_xy += cb.sum_xy;
  ca.sum_yy += cb.sum_yy;
  ca.min_x = std::min(ca.min_x, cb.min_x);
  ca.max_x = std::max(ca.max_x, cb.max_x);
  ca.min_y = std::min(ca.min_y, cb.min_y);
  ca.max_y = std::max(ca.max_y, cb.max_y);
  comps_[size_t(b)].parent = a;
}

// Joins the runs of row y (cur_) to the overlapping same-class runs of row y-1 (prev_), creates
// components for the unconnected ones and adds each run's area/moments/bbox to its root.
void ColorBlobExtractor::add_run_row(int y, std::vector<Run>* all_runs) {
  size_t j = 0;
  const size_t np = prev_.size();
  for (Run& r : cur_) {
    while (j < np && prev_[j].x1 < r.x0) ++j;  // prev runs left of r can not touch later runs either
    int label = -1;
    for (size_t k = j; k < np && prev_[k].x0 <= r.x1; ++k) {
      if (prev_[k].cls != r.cls) continue;
      if (label < 0)
        label = find(prev_[k].label);
      else
        unite(label, prev_[k].label), label = find(label);
    }
    if (label < 0) {
      label = int(comps_.size());
      comps_.push_back(Comp{0, 0, 0, 0, 0, 0, r.x0, r.x1, y, y, label, r.cls});
    }
    r.label = label;
    Comp& c = comps_[size_t(label)];
    const int64_t len = r.x1 - r.x0 + 1;
    c.area += len;
    const int64_t run_x = (int64_t(r.x0) + r.x1) * len / 2;
    // sum of x^2 over x0..x1 = S(x1) - S(x0 - 1), S(n) = n (n + 1) (2n + 1) / 6.
    const auto squares = [](int64_t m) { return m * (m + 1) * (2 * m + 1) / 6; };
    c.sum_x += run_x;
    c.sum_y += int64_t(y) * len;
    c.sum_xx += squares(r.x1) - squares(int64_t(r.x0) - 1);
    c.sum_xy += int64_t(y) * run_x;
    c.sum_yy += int64_t(y) * y * len;
    c.min_x = std::min(c.min_x, r.x0);
    c.max_x = std::max(c.max_x, r.x1);
    c.max_y = std::max(c.max_y, y);
    if (all_runs) all_runs->push_back(Run{r.x0, r.x1, label, y});  // cls field reused as row for painting
  }
  run_count_ += cur_.size();
  std::swap(prev_, cur_);
}

ColorBlob ColorBlobExtractor::blob_of(const Comp& c, int width, int height) const {
  ColorBlob b;
  b.color = c.cls - 1;
  b.area = c.area;
  const double inv = 1.0 / double(c.area);
  b.centroid = {double(c.sum_x) / double(c.area), double(c.sum_y) / double(c.area)};
  b.covariance = {double(c.sum_xx) * inv - b.centroid.x * b.centroid.x,
                  double(c.sum_xy) * inv - b.centroid.x * b.centroid.y,
                  double(c.sum_yy) * inv - b.centroid.y * b.centroid.y};
  b.bbox = cv::Rect(c.min_x, c.min_y, c.max_x - c.min_x + 1, c.max_y - c.min_y + 1);
  b.touches_edge = c.min_x == 0 || c.min_y == 0 || c.max_x == width - 1 || c.max_y == height - 1;
  return b;
}

namespace {

// Cuts one row of classes into runs of equal non-zero class. class_at(x) is inlined.
template <class Run, class ClassAt>
inline void scan_runs(int width, std::vector<Run>& out, ClassAt&& class_at) {
  out.clear();
  int cur = 0, start = 0;
  for (int x = 0; x < width; ++x) {
    const int c = class_at(x);
    if (c != cur) {
      if (cur) out.push_back(Run{start, x - 1, -1, cur});
      cur = c;
      start = x;
    }
  }
  if (cur) out.push_back(Run{start, width - 1, -1, cur});
}

// True when none of the 5 pixels at p (reads 18 bytes) has chroma max - min >= thr, i.e. all five
// are certainly class 0 (ColorLut::min_chroma). Bytes 0,3,6,9,12 of max/min over (p, p+1, p+2)
// are exactly the per-pixel max/min.
inline bool five_pixels_background(const uint8_t* p, __m128i thr) {
  const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
  const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 1));
  const __m128i c = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 2));
  const __m128i chroma = _mm_subs_epu8(_mm_max_epu8(_mm_max_epu8(a, b), c), _mm_min_epu8(_mm_min_epu8(a, b), c));
  const __m128i ge = _mm_cmpeq_epi8(_mm_max_epu8(chroma, thr), chroma);  // chroma >= thr
  return (_mm_movemask_epi8(ge) & 0x1249) == 0;                          // bits 0, 3, 6, 9, 12
}

// The 8-bit-LUT row scan: a pixel's table index is its 3 bytes read as one word (masked), and
// runs of background are skipped 5 pixels at a time by the chroma pre-filter. kTables: the bytes
// go through per-channel tables first (the pre-filter, which reads the raw bytes, is then off).
// kMasked: only the mask's open spans are looked at (found 16 bytes at a time), the rest is 0.
template <bool kMasked, bool kTables, class Run>
inline void scan_row_lut8(const uint8_t* px, const uint8_t* m, int w, const uint8_t* table, const uint64_t* coarse,
                          int min_chroma, const ChannelTables* tables, std::vector<Run>& out) {
  out.clear();
  int cur = 0, start = 0;
  auto step = [&](int xx, int c) {
    if (c != cur) {
      if (cur) out.push_back(Run{start, xx - 1, -1, cur});
      cur = c;
      start = xx;
    }
  };
  auto class_of = [&](int xx) {
    uint32_t v;
    if (kTables || xx == w - 1) {  // the last pixel: only its own 3 bytes may be read
      const uint8_t* p = px + 3 * xx;
      if constexpr (kTables) {
        const auto& t = *tables;
        v = uint32_t(t[0][p[0]]) | (uint32_t(t[1][p[1]]) << 8) | (uint32_t(t[2][p[2]]) << 16);
      } else {
        v = uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16);
      }
    } else {
      std::memcpy(&v, px + 3 * xx, 4);  // reads one byte of the next pixel
      v &= 0xFFFFFFu;
    }
    // The 4 KiB bit set first: a pixel far from every glove colour never loads the 16 MiB table.
    const size_t ci = ColorLut::coarse_index(v & 0xFFu, (v >> 8) & 0xFFu, v >> 16);
    if (!((coarse[ci >> 6] >> (ci & 63)) & 1u)) return 0;
    return int(table[v]);
  };
  const bool prefilter = !kTables && min_chroma > 0;
  const __m128i thr = _mm_set1_epi8(char(uint8_t(std::clamp(min_chroma, 1, 255))));
  // Pixels [a, b), none masked: five at a time past the chroma pre-filter, which reads 18 bytes.
  auto span = [&](int a, int b) {
    int x = a;
    if (prefilter)
      while (x + 5 <= b && x + 6 <= w) {
        if (five_pixels_background(px + 3 * x, thr)) {
          step(x, 0);
          x += 5;
          continue;
        }
        for (const int end = x + 5; x < end; ++x) step(x, class_of(x));
      }
    for (; x < b; ++x) step(x, class_of(x));
  };
  if constexpr (kMasked) {
    for (int x = 0; x < w;) {
      const int open = next_byte_where(m, x, w, true);
      if (open > x) step(x, 0);
      if (open >= w) break;
      x = next_byte_where(m, open, w, false);
      span(open, x);
    }
  } else {
    span(0, w);
  }
  if (cur) out.push_back(Run{start, w - 1, -1, cur});
}

}  // namespace

void ColorBlobExtractor::scan(const cv::Mat& bgr, const cv::Mat& mask, const ChannelTables* tables) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw InputError("colour blobs: expected a non-empty 8-bit BGR frame");
  if (!mask.empty() && (mask.type() != CV_8U || mask.size() != bgr.size()))
    throw InputError("colour blobs: the mask must be CV_8U and the size of the frame");
  if (lut_->empty()) throw InputError("colour blobs: the colour LUT is not built");
  const int w = bgr.cols, h = bgr.rows;
  comps_.clear();
  prev_.clear();
  run_count_ = 0;
  const uint8_t* table = lut_->data();
  const uint64_t* coarse = lut_->coarse();
  const int bits = lut_->bits();
  const int min_chroma = lut_->min_chroma();
  for (int y = 0; y < h; ++y) {
    const uint8_t* px = bgr.ptr<uint8_t>(y);
    const uint8_t* m = mask.empty() ? nullptr : mask.ptr<uint8_t>(y);
    if (bits == 8) {
      if (m && tables)
        scan_row_lut8<true, true>(px, m, w, table, coarse, min_chroma, tables, cur_);
      else if (tables)
        scan_row_lut8<false, true>(px, m, w, table, coarse, min_chroma, tables, cur_);
      else if (m)
        scan_row_lut8<true, false>(px, m, w, table, coarse, min_chroma, tables, cur_);
      else
        scan_row_lut8<false, false>(px, m, w, table, coarse, min_chroma, tables, cur_);
    } else {
      const ColorLut& lut = *lut_;
      scan_runs(w, cur_, [&](int x) {
        const uint8_t* p = px + 3 * x;
        if (m && !m[x]) return 0;
        if (tables) return int(lut.classify((*tables)[0][p[0]], (*tables)[1][p[1]], (*tables)[2][p[2]]));
        return int(lut.classify(p[0], p[1], p[2]));
      });
    }
    add_run_row(y, nullptr);
  }
}

void ColorBlobExtractor::process(const cv::Mat& bgr, std::vector<ColorBlob>& largest, const cv::Mat& mask) {
  scan(bgr, mask);
  const int w = bgr.cols, h = bgr.rows;
  const int n = lut_->num_colors();
  largest.resize(size_t(n));
  for (int i = 0; i < n; ++i) largest[size_t(i)] = ColorBlob{i, 0, {}, {}, false};
  for (size_t i = 0; i < comps_.size(); ++i) {
    const Comp& c = comps_[i];
    if (c.parent != int(i)) continue;
    ColorBlob& best = largest[size_t(c.cls - 1)];
    if (c.area > best.area) best = blob_of(c, w, h);
  }
  for (ColorBlob& b : largest)
    if (b.area > 0 && b.area < cfg_.min_area) b = ColorBlob{b.color, 0, {}, {}, false};
}

void ColorBlobExtractor::components(const cv::Mat& bgr, const cv::Rect& roi, const cv::Mat& roi_mask,
                                    std::vector<ColorBlob>& out, const ChannelTables* tables) {
  const cv::Rect r = roi & cv::Rect(0, 0, bgr.cols, bgr.rows);
  out.clear();
  if (r.empty()) return;
  scan(bgr(r), roi_mask, tables);
  for (size_t i = 0; i < comps_.size(); ++i) {
    if (comps_[i].parent != int(i)) continue;
    ColorBlob b = blob_of(comps_[i], r.width, r.height);
    b.centroid += cv::Point2d(r.x, r.y);
    b.bbox += r.tl();
    b.touches_edge = b.bbox.x == 0 || b.bbox.y == 0 || b.bbox.br().x == bgr.cols || b.bbox.br().y == bgr.rows;
    out.push_back(b);
  }
}

void ColorBlobExtractor::label_all(const cv::Mat& class_image, std::vector<ColorBlob>& components, cv::Mat* labels) {
  if (class_image.empty() || class_image.type() != CV_8U)
    throw InputError("colour blobs: label_all expects a CV_8U class image");
  const int w = class_image.cols, h = class_image.rows;
  comps_.clear();
  prev_.clear();
  all_runs_.clear();
  run_count_ = 0;
  for (int y = 0; y < h; ++y) {
    const uint8_t* row = class_image.ptr<uint8_t>(y);
    scan_runs(w, cur_, [&](int x) { return int(row[x]); });
    add_run_row(y, labels ? &all_runs_ : nullptr);
  }
  components.clear();
  std::vector<int> compact(comps_.size(), 0);
  for (size_t i = 0; i < comps_.size(); ++i) {
    if (comps_[i].parent != int(i)) continue;
    components.push_back(blob_of(comps_[i], w, h));
    compact[i] = int(components.size());
  }
  if (labels) {
    labels->create(h, w, CV_32S);
    labels->setTo(0);
    for (const Run& r : all_runs_) {
      int* row = labels->ptr<int>(r.cls);
      const int id = compact[size_t(find(r.label))];
      for (int x = r.x0; x <= r.x1; ++x) row[x] = id;
    }
  }
}

}  // namespace handsight
