// Chain codes, contours and the direction-cancellation vector (seed 003 §4.1-4.2).
#include "handsight/blobs/chain_code.hpp"

#include <algorithm>
#include <cstdlib>

#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"

namespace handsight {

namespace {
constexpr int kDx[8] = {0, 1, 1, 1, 0, -1, -1, -1};
constexpr int kDy[8] = {1, 1, 0, -1, -1, -1, 0, 1};
// +1 for codes 0..3, -1 for their opposites 4..7.
inline int code_sign(int c) { return c < 4 ? 1 : -1; }
}  // namespace

cv::Point chain_step(int code) { return {kDx[code & 7], kDy[code & 7]}; }

int chain_code_of(int dx, int dy) {
  for (int c = 0; c < 8; ++c)
    if (kDx[c] == dx && kDy[c] == dy) return c;
  return -1;
}

void trace_contours(const cv::Mat& mask, const ContourOptions& opt, std::vector<ChainContour>& out,
                    const cv::Mat& edge) {
  out.clear();
  if (mask.empty()) return;
  if (mask.type() != CV_8UC1) throw InputError("trace_contours: mask must be CV_8UC1");
  if (!edge.empty() && (edge.size() != mask.size() || edge.type() != CV_8UC1))
    throw InputError("trace_contours: edge must be CV_8UC1 of the mask's size");
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  for (auto& pts : contours) {
    if (pts.size() < 2) continue;
    // Pixel count of the blob from its boundary polygon: area + half the boundary + 1 (Pick).
    const auto area = static_cast<int64_t>(cv::contourArea(pts) + pts.size() / 2.0 + 1);
    if (area < opt.min_area) continue;
    ChainContour c;
    c.area = area;
    c.bbox = cv::boundingRect(pts);
    c.codes.resize(pts.size());
    for (size_t k = 0; k < pts.size(); ++k) {
      const cv::Point d = pts[(k + 1) % pts.size()] - pts[k];
      const int code = chain_code_of(d.x, d.y);
      if (code < 0) throw Error("trace_contours: boundary points are not 8-neighbours");
      c.codes[k] = static_cast<uint8_t>(code);
    }
    if (!edge.empty())
      for (const auto& p : pts)
        if (edge.at<uchar>(p)) {
          c.touches_roi_edge = true;
          break;
        }
    c.points = std::move(pts);
    out.push_back(std::move(c));
  }
  std::sort(out.begin(), out.end(), [](const ChainContour& a, const ChainContour& b) { return a.area > b.area; });
}

Dcv direction_cancellation(const uint8_t* codes, size_t n) {
  Dcv v{0, 0, 0, 0};
  for (size_t k = 0; k < n; ++k) v[codes[k] & 3] += code_sign(codes[k]);
  return v;
}

void direction_cancellation_all(const std::vector<uint8_t>& codes, int s, std::vector<Dcv>& out) {
  const auto n = static_cast<int64_t>(codes.size());
  out.resize(codes.size());
  if (n == 0) return;
  auto at = [&](int64_t k) { return codes[static_cast<size_t>(((k % n) + n) % n)]; };
  Dcv v{0, 0, 0, 0};
  for (int64_t k = -s; k <= s; ++k) v[at(k) & 3] += code_sign(at(k));
  out[0] = v;
  for (int64_t i = 1; i < n; ++i) {
    const int leave = at(i - 1 - s), enter = at(i + s);
    v[leave & 3] -= code_sign(leave);
    v[enter & 3] += code_sign(enter);
    out[static_cast<size_t>(i)] = v;
  }
}

int find_fingertip(const std::vector<uint8_t>& codes, const FingertipCriteria& c, std::vector<Dcv>& scratch,
                   const std::vector<uint8_t>* skip, int* norm) {
  direction_cancellation_all(codes, c.s, scratch);
  int best = -1, best_norm = 1 << 30;
  for (size_t i = 0; i < scratch.size(); ++i) {
    if (skip && i < skip->size() && (*skip)[i]) continue;
    const Dcv& v = scratch[i];
    const int a0 = std::abs(v[0]), a1 = std::abs(v[1]), a2 = std::abs(v[2]), a3 = std::abs(v[3]);
    if (a0 > c.max_component || a1 > c.max_component || a2 > c.max_component || a3 > c.max_component) continue;
    const int l1 = a0 + a1 + a2 + a3;
    if (l1 > c.max_norm || l1 >= best_norm) continue;
    best_norm = l1;
    best = static_cast<int>(i);
  }
  if (norm) *norm = best < 0 ? -1 : best_norm;
  return best;
}

}  // namespace handsight
