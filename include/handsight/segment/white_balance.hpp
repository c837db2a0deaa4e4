#pragma once
// Online white balance from a reference-white surface (seed 000's open problem: "white balance
// and lighting"). The glove's own white cloth is the reference: under a light the camera is not
// balanced for, the cloth takes the light's colour and every patch's hue moves with it. The cast
// is estimated per channel from cloth pixels (the middle half by brightness: no clipped
// highlights, no shadow), smoothed over frames, and undone by per-channel gains applied as one
// look-up table pass. A dead band keeps the gains at exactly 1 while the cast stays within what
// the palette's calibration already spans (the picture is then not touched at all), and the
// gains are bounded, so a wrong reference cannot drive the picture arbitrarily far.
//
// Gray-world on a known white, per channel, in the camera's encoded values: a light or exposure
// change scales each linear channel; under a power-law tone curve that is a per-channel scale of
// the encoded values too, which a gain undoes exactly (until a channel clips).
#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace handsight {

struct WhiteBalanceConfig {
  double rate = 0.3;          ///< share of a new frame's estimate in the smoothed one
  double dead_band = 0.03;    ///< |log cast| per channel left alone (the palette spans it)
  double max_log_gain = 0.9;  ///< gains are bounded to exp(+-this)
  int min_pixels = 20;        ///< fewer reference pixels in a frame: no update
};

class WhiteBalance {
 public:
  explicit WhiteBalance(WhiteBalanceConfig c = {});
  /// Reference-white pixels as they appear in the *corrected* picture (after apply() with the
  /// current gains). Reorders `white` (partial sort by brightness). Returns false (no update)
  /// when there are fewer than min_pixels.
  bool observe(std::vector<cv::Vec3b>& white);
  /// Back to no correction (the reference was lost for long: its estimate is stale).
  void reset();
  /// Some gain differs from 1 (apply() then changes the picture).
  bool active() const { return active_; }
  /// Per-channel gains B, G, R.
  const cv::Vec3d& gains() const { return gains_; }
  /// The smoothed cast per channel, log(grey level / channel), before the dead band.
  const cv::Vec3d& cast() const { return cast_; }
  /// `bgr` with the gains (saturating), one LUT pass into `out`; returns `bgr` itself when not
  /// active (no copy). `out` may be a view of the right size (it is written, not reallocated).
  const cv::Mat& apply(const cv::Mat& bgr, cv::Mat& out) const;
  /// The same in place (nothing when not active).
  void apply_in_place(cv::Mat& bgr) const;
  /// The per-channel tables apply() reads pixels through (identity when not active): for a
  /// reader that corrects only the pixels it looks at.
  const std::array<std::array<uint8_t, 256>, 3>& tables() const { return table_; }

 private:
  WhiteBalanceConfig cfg_;
  cv::Vec3d cast_{0, 0, 0}, gains_{1, 1, 1};
  bool active_ = false;
  /// saturate(v * gain_c) per channel c (B, G, R). Three byte tables read pixel by pixel:
  /// a quarter faster than cv::LUT's interleaved 3-channel table on a glove box.
  std::array<std::array<uint8_t, 256>, 3> table_{};
  void set_gains(const cv::Vec3d& g);
};

}  // namespace handsight
