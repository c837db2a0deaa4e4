#pragma once
// The white glove cloth around the coloured patches (seed 000 §3.5: "a white glove"), found at
// reduced resolution: bright low-saturation pixels, a 3x3 morphological close, 8-connected
// regions. The glove tracker keeps only colour components whose ring of white cloth belongs
// to the region that rings the most distinct palette colours, so backdrop blobs of the
// glove's hues (away from the glove) are dropped.
#include <algorithm>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "handsight/segment/white_balance.hpp"

namespace handsight {

struct GloveMaskConfig {
  int factor = 4;               ///< downsampling factor (640x480 -> 160x120)
  int min_value = 110;          ///< max(B,G,R) of a white pixel (0..255)
  double max_saturation = 0.3;  ///< (max - min) / max of a white pixel
};

class GloveMask {
 public:
  explicit GloveMask(GloveMaskConfig c = {});
  /// Finds the white regions of a BGR frame. No allocation per frame once warmed up. With
  /// `balance`, the reduced frame (small()) is white-balanced first: 1/16 of the pixels.
  void compute(const cv::Mat& bgr, const WhiteBalance* balance = nullptr);
  /// White region label (1..regions()) at full-resolution pixel (x, y); 0 = not white.
  int label_at(int x, int y) const {
    const int sx = x / cfg_.factor, sy = y / cfg_.factor;
    if (sx < 0 || sy < 0 || sx >= labels_.cols || sy >= labels_.rows) return 0;
    return labels_.at<int>(sy, sx);
  }
  int regions() const { return regions_; }
  /// CV_32S region labels at low resolution (0 = not white).
  const cv::Mat& labels() const { return labels_; }
  /// Low-resolution pixels of region `label`.
  int area(int label) const;
  /// Bounding box of region `label` in full-resolution pixels (empty for no region).
  cv::Rect bbox(int label) const;
  const cv::Mat& white() const { return white_; }  ///< CV_8U 0/255 at low resolution (after the close)
  const GloveMaskConfig& config() const { return cfg_; }
  const cv::Mat& small() const { return small_; }  ///< the frame shrunk by `factor` (INTER_AREA)
  /// The white test itself (shared with the full-resolution ring test).
  static bool is_white(const uint8_t* bgr, int min_value, double max_saturation) {
    const int mx = std::max(bgr[0], std::max(bgr[1], bgr[2])), mn = std::min(bgr[0], std::min(bgr[1], bgr[2]));
    return mx >= min_value && (mx - mn) < max_saturation * mx;
  }

 private:
  GloveMaskConfig cfg_;
  cv::Mat small_, balanced_, raw_, white_, labels_, stats_, kernel_;
  /// stats_ (OpenCV's layout: left, top, width, height, area per label) from labels_.
  void region_stats();
  int regions_ = 0;
};

}  // namespace handsight
