#pragma once
// Contours as 8-connected chain codes and the direction-cancellation vector (seed 003 §4.1-4.2).
//
// Codes follow the seed's Figure 5(a), with north up (image row 0) and y growing south:
//   0 south, 1 south-east, 2 east, 3 north-east, 4 north, 5 north-west, 6 west, 7 south-west.
// The groups G_j = {j, j+4} hold two opposite directions. The direction-cancellation vector
// (DCV) of position i sums, per group, +1 for each code j and -1 for each code j+4 over the
// 2s+1 codes k = i-s .. i+s (indices wrap: the contour is closed). This is the seed's
// "difference between the number of codes going one direction and the number going the
// opposite direction"; its printed formula ((c - g(c))/4 - 1) gives 0/-1 per code, which
// would not cancel, so the text's ±1 reading is the one implemented.
#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace handsight {

/// (dx, dy) of chain code c (0..7) in image coordinates (y down).
cv::Point chain_step(int code);
/// The code of the unit step (dx, dy) (each in -1..1, not both 0); -1 otherwise.
int chain_code_of(int dx, int dy);

/// One closed outer boundary: points[k + 1] = points[k] + chain_step(codes[k]) (indices mod n).
struct ChainContour {
  std::vector<cv::Point> points;
  std::vector<uint8_t> codes;
  int64_t area = 0;  ///< pixels of the blob it bounds
  cv::Rect bbox;
  bool touches_roi_edge = false;  ///< the blob reaches the border of the searched region
};

struct ContourOptions {
  int min_area = 400;  ///< blobs with fewer pixels are ignored (px)
};

/// The outer boundary of every 8-connected blob of non-zero pixels in `mask` (CV_8UC1) with at
/// least min_area pixels, as a chain code, largest first. `edge` (optional, CV_8UC1, same size):
/// non-zero where the searched region ends (a blob reaching it is marked touches_roi_edge).
/// Blobs of one pixel row/column still yield a closed chain (there and back).
void trace_contours(const cv::Mat& mask, const ContourOptions& opt, std::vector<ChainContour>& out,
                    const cv::Mat& edge = cv::Mat());

using Dcv = std::array<int, 4>;

/// The DCV of one span of codes (every code counted once): the whole closed tour of a
/// contour sums to zero in every group.
Dcv direction_cancellation(const uint8_t* codes, size_t n);

/// The DCV of every position of a closed chain over the 2s+1 codes i-s..i+s, in one O(n)
/// sliding pass (box filter: add the entering code, remove the leaving one). `out` is resized
/// to codes.size(). An empty chain gives an empty result.
void direction_cancellation_all(const std::vector<uint8_t>& codes, int s, std::vector<Dcv>& out);

struct FingertipCriteria {
  int s = 40;              ///< half window (codes)
  int max_component = 12;  ///< |v_j| <= this for every group
  int max_norm = 30;       ///< sum |v_j| <= this
};

/// Seed 003 §4.2: the position with the smallest L1 norm among those passing the criteria;
/// -1 when none passes. `skip` (optional, size n): positions flagged non-zero are not candidates
/// (e.g. where the contour runs along the searched region's edge). `norm` receives the winner's.
int find_fingertip(const std::vector<uint8_t>& codes, const FingertipCriteria& c, std::vector<Dcv>& scratch,
                   const std::vector<uint8_t>* skip = nullptr, int* norm = nullptr);

}  // namespace handsight
