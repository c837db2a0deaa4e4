#pragma once
// Masked patch correlation along a rectified row: the score of a left-view patch at each
// placement in a right-view strip, comparing only the patch's masked pixels (a hand's skin,
// not the backdrop beside it, 1-2 m farther and so at another disparity).
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace handsight::geometry {

/// Computes what cv::matchTemplate(strip, patch, out, cv::TM_CCOEFF_NORMED, mask) computes for
/// a binary mask (non-zero = compared), for a strip as tall as the patch: one row of scores,
/// out.cols = strip.cols - patch.cols + 1, CV_32F. OpenCV's masked path runs several
/// whole-image correlations by DFT, which for a 41 px patch and a few dozen placements costs
/// far more than the direct sums here (bench/geometry_patch_match.cpp measures both). A
/// placement whose masked strip pixels are all alike (no variance) scores 0. Buffers are reused
/// between calls: no allocation once sizes repeat.
class MaskedRowMatcher {
 public:
  /// strip, patch: CV_8UC1 or CV_8UC3, same type, strip.rows == patch.rows, strip.cols >=
  /// patch.cols; mask: CV_8UC1 of the patch's size. Throws InputError otherwise. With fewer than
  /// two masked pixels, or a masked patch with no variance, every score is 0.
  void match(const cv::Mat& strip, const cv::Mat& patch, const cv::Mat& mask, cv::Mat& out);

 private:
  std::vector<float> templ_;  // zero-mean masked template, per channel plane, patch-sized
  std::vector<float> weight_;  // mask as 0/1, patch-sized
  std::vector<float> strip_;   // strip per channel plane
  std::vector<float> num_;     // per placement: Σ T'·I
  std::vector<double> var_;    // per placement: Σc masked variance sum of the strip
  std::vector<int32_t> sum_, sq_, ints_;  // per placement ΣM·I, ΣM·I² (one channel); a strip row
};

}  // namespace handsight::geometry
