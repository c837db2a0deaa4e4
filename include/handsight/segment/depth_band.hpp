#pragma once
// Hand segmentation of seed 004 §3.2: the nearest-depth band and the HSV skin colour path.
//  - Depth (§3.2.1): D_min = the nearest reading (robust: the first 10 mm histogram bin holding
//    `min_near_pixels` readings), hand = D_min <= D < D_min + D_thr, D_thr 90-100 mm. The
//    threshold is adaptive (§3.2.2): it widens from d_thr_min to d_thr_max until the band's
//    centre of gravity COG_D meets the skin colour's COG_rgb (within cog_tol_px).
//  - COG_D: the seed finds it by coarse LCFC (M_thr 0.3) giving one cluster; the centre of one
//    cluster is, by eq. (1), the mean of its inputs, so COG_D is the mean of the band's pixels.
//  - Colour (§3.2.2): skin when H in [0, 0.14] (H / 360), S in [0.2, 0.68], V in [0.36, 1]; a
//    65,536-entry table on the 5-6-5 bits of B, G, R (one look-up per pixel). COG_rgb weights
//    each skin pixel by its brightness (r + g + b) / 3 (Fig. 7).
//  - The colour path alone runs when there is no depth, or when the band holds no hand-sized
//    blob (the hand is not the nearest object).
// The hand is the largest 8-connected component of the mask; its box is the "adjacent grid".
#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace handsight {

struct SkinHsv {
  double h_min = 0, h_max = 0.14;  ///< H normalised by 360
  double s_min = 0.2, s_max = 0.68;
  double v_min = 0.36, v_max = 1.0;
  bool operator==(const SkinHsv&) const = default;
};

struct HandSegmentOptions {
  int d_thr_min = 90;        ///< mm (seed: 90-100)
  int d_thr_max = 100;       ///< mm
  int d_thr_step = 2;        ///< mm per widening step
  double cog_tol_px = 6;     ///< COG_D "meets" COG_rgb within this
  int min_depth = 200;       ///< mm; nearer readings are noise
  int max_depth = 4000;      ///< mm
  int min_near_pixels = 30;  ///< readings the nearest 10 mm bin needs to be D_min
  int min_pixels = 120;      ///< a smaller blob is not a hand
  bool use_color = true;     ///< refine D_thr by COG_rgb, fall back to skin when depth fails
  SkinHsv skin;
};

struct HandSegment {
  bool found = false;
  bool from_color = false;   ///< the colour path found it (no depth, or no hand in the band)
  cv::Rect box;              ///< the hand's box (the seed's adjacent grid)
  cv::Mat mask;              ///< full frame, 255 = hand (only inside `box`)
  int d_min = 0, d_thr = 0;  ///< mm (depth path)
  cv::Point2d cog_d{0, 0}, cog_rgb{0, 0};
  bool has_cog_rgb = false;
  int pixels = 0;
  int largest_pixels = 0;  ///< the largest blob seen (also when it was too small)
};

class HandSegmenter {
 public:
  explicit HandSegmenter(HandSegmentOptions o = {});
  /// depth: CV_16UC1 mm (may be empty); color: CV_8UC3 BGR registered to it (may be empty).
  void segment(const cv::Mat& depth, const cv::Mat& color, HandSegment& out);
  /// The skin table's verdict for one BGR pixel (the table look-up).
  bool skin(const cv::Vec3b& bgr) const { return lut_[key(bgr)] != 0; }
  /// The seed's rule for one pixel, computed directly (tests compare the table to it).
  static bool skin_direct(const cv::Vec3b& bgr, const SkinHsv& s);
  const HandSegmentOptions& options() const { return opt_; }

 private:
  static uint16_t key(const cv::Vec3b& p) {
    return static_cast<uint16_t>(((p[2] >> 3) << 11) | ((p[1] >> 2) << 5) | (p[0] >> 3));
  }
  bool largest_blob(const cv::Mat& bin, cv::Rect roi, HandSegment& out);
  bool segment_color(const cv::Mat& color, HandSegment& out);
  HandSegmentOptions opt_;
  std::vector<uint8_t> lut_;
  cv::Mat band_, skin_, labels_, stats_, cents_;
  std::array<int, 512> hist_{};
  std::array<uint16_t, 512> bin_min_{};
};

}  // namespace handsight
