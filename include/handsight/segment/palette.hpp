#pragma once
// Glove palette (seed 000 §3.4: "drag a box over a coloured region ... the average and standard
// deviation are calculated and saved") and the RGB -> colour-index look-up table that makes the
// per-pixel classification one memory load (seed 000 §3.3.1 converts every pixel to HSV and
// compares the hue against the palette; here that comparison is precomputed for all 2^24 colours).
//
// Colour model: HSV hexcone (the one cv::cvtColor uses for float images): V = max/255,
// S = (max-min)/max, H in degrees [0,360). A pixel belongs to colour i when
//   circular |H - hue_mean_i| <= hue_sigmas * hue_std_i  and  sat_min_i <= S <= sat_max_i
//   and  val_min_i <= V <= val_max_i.
// When several colours accept a pixel, the one with the smallest |dH| / hue_std wins (ties: the
// lower index). Grey pixels (max == min) have S = 0 and no hue: they never match a colour with
// sat_min > 0, and with sat_min == 0 they are compared with H = 0.
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace handsight {

struct PaletteColor {
  std::string name;
  double hue_mean = 0;                   // degrees [0,360)
  double hue_std = 5;                    // degrees
  double sat_min = 0.25, sat_max = 1.0;  // [0,1]
  double val_min = 0.15, val_max = 1.0;  // [0,1]
};

struct Palette {
  std::vector<PaletteColor> colors;  // index = colour id used everywhere
  double hue_sigmas = 2.5;           // accept |hue - mean| <= hue_sigmas * std (on the circle)

  void save(const std::string& path) const;      // OpenCV FileStorage YAML, atomic
  static Palette load(const std::string& path);  // throws InputError naming the file
  /// Throws InputError (prefixed with `what`) when a value is out of range, a name is empty or
  /// repeated, or there are more than ColorLut::kMaxColors colours.
  void validate(const std::string& what = "palette") const;
  /// Index of the colour called `name`, or -1.
  int find(const std::string& name) const;
  /// Adds `c`, or replaces the colour with the same name; returns its index.
  int add_or_replace(const PaletteColor& c);
  /// Adds `c`, or widens the colour with the same name so it accepts what either accepted:
  /// the hue interval becomes the smallest arc covering both (+-hue_sigmas*std each), S/V
  /// bounds the union. For calibrating one colour under several lights. Returns its index.
  int add_or_merge(const PaletteColor& c);

  // Seed 000 calibration: mean/std of the box's hue (+ s/v bounds) -> a colour.
  // Only "coloured" pixels of the box take part (S >= kCalibrationMinSat, V >= kCalibrationMinVal),
  // so a box that also covers white glove cloth still measures the patch. Hue mean/std are
  // circular (atan2 of the mean unit vector; std = RMS of the wrapped differences, at least 1.5
  // degrees). sat_min / val_min = half the 5th percentile of the box's S / V (at least 0.1 /
  // 0.08): darker, less saturated renderings of the same colour (seed §3.2.1, Fig. 3-1) still match.
  // Throws InputError when the box leaves the image or holds no coloured pixel.
  static PaletteColor from_region(const cv::Mat& bgr, const cv::Rect& box, const std::string& name);
  /// One colour calibrated from many boxes pooled (many frames, many lights; the single-box
  /// statistics above describe one lighting only). Boxes whose median saturation is below 0.6 x
  /// the boxes' median are dropped (they landed on white cloth). Over the coloured pixels within 30
  /// degrees of their hue mode (boxes that landed on another colour are a minority): hue window
  /// = the 0.5th..99.5th percentile of the hue differences to their circular mean, widened by
  /// 2 degrees each side (hue_mean = its centre, hue_std = its half width / hue_sigmas);
  /// sat_min = 1st percentile of S - 0.05 (at least 0.2), val_min = 0.8 x 1st percentile of V
  /// (at least 0.08); maxima 1. Trimming the tails makes a stray box (a patch half hidden, its
  /// centre on white cloth or the backdrop) cost nothing, unlike widening by add_or_merge.
  /// Throws InputError when a box leaves its image or no box holds a coloured pixel.
  /// `boxes_used` (optional) gets how many boxes took part (held coloured pixels, not on cloth).
  static PaletteColor from_regions(const std::vector<std::pair<cv::Mat, cv::Rect>>& boxes, const std::string& name,
                                   double hue_sigmas, int* boxes_used = nullptr);
  static constexpr double kCalibrationMinSat = 0.2;
  static constexpr double kCalibrationMinVal = 0.1;
};

/// HSV of one 8-bit pixel in the model above (h degrees [0,360), s and v in [0,1]).
void bgr_to_hsv(uint8_t b, uint8_t g, uint8_t r, double& h, double& s, double& v);

/// The palette rule applied directly (no table): 0 = no glove colour, else 1 + colour index.
uint8_t classify_direct(const Palette& p, uint8_t b, uint8_t g, uint8_t r);

/// RGB -> colour index LUT: classify(b,g,r) returns 0 for "no glove colour", else 1 + colour index.
/// bits = quantisation per channel: 8 = exact (2^24 entries, 16 MiB), 7 = 2 MiB, 6 = 256 KiB
/// (the cell is classified by its centre colour). Default: 8 (chosen by measurement, see
/// bench/glove_segment.cpp: glove frames touch few distinct colours, so the big table stays hot).
class ColorLut {
 public:
  static constexpr int kMaxColors = 254;
  ColorLut() = default;
  explicit ColorLut(const Palette& p, int bits = 8) { build(p, bits); }
  void build(const Palette& p) { build(p, 8); }
  void build(const Palette& p, int bits);
  uint8_t classify(uint8_t b, uint8_t g, uint8_t r) const { return table_[index(b, g, r)]; }
  /// Layout: b in the low bits, r in the high bits, so at 8 bits the index of a pixel is its
  /// three bytes read as one little-endian word (masked to 24 bits).
  size_t index(uint8_t b, uint8_t g, uint8_t r) const {
    return (size_t(r >> shift_) << (2 * bits_)) | (size_t(g >> shift_) << bits_) | size_t(b >> shift_);
  }
  /// Every pixel whose chroma max(b,g,r) - min(b,g,r) is below this maps to 0 (a cheap
  /// exact pre-filter used to skip background pixels 5 at a time).
  int min_chroma() const { return min_chroma_; }
  int bits() const { return bits_; }
  int num_colors() const { return num_colors_; }
  size_t size_bytes() const { return table_.size(); }
  bool empty() const { return table_.empty(); }
  const uint8_t* data() const { return table_.data(); }
  /// Classifies a whole BGR image into a CV_8U class image (0 = none, 1 + colour index).
  void classify_image(const cv::Mat& bgr, cv::Mat& classes) const;
  /// An exact pre-filter in 4 KiB: bit coarse_index(b, g, r) of this bit set is clear when every
  /// colour of the 8x8x8 block of (b, g, r) maps to 0. At 8 bits most scanned pixels are not a
  /// glove colour, and the bit set (in L1) spares their load from the 16 MiB table.
  const uint64_t* coarse() const { return coarse_.data(); }
  static size_t coarse_index(uint32_t b, uint32_t g, uint32_t r) { return (r >> 3) << 10 | (g >> 3) << 5 | (b >> 3); }

 private:
  std::vector<uint8_t> table_;
  std::vector<uint64_t> coarse_;  ///< 32^3 bits, see coarse()
  int bits_ = 8, shift_ = 0, num_colors_ = 0, min_chroma_ = 256;
};

}  // namespace handsight
