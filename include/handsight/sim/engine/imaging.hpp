#pragma once
// The simulator's one imaging chain, applied to every rendered colour image:
//   motion blur of moving hands (composited over the still background)
//   -> optics blur -> exposure and white balance (per-channel gains in linear light)
//   -> vignetting -> signal-dependent sensor noise scaled by gain -> optional JPEG round trip.
// Everything is driven by explicit parameters and a per-frame seed: deterministic.
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

namespace handsight::sim {

struct ImagingParams {
  double exposure = 1.0;             ///< multiplies linear light
  cv::Vec3d white_balance{1, 1, 1};  ///< per-channel gains B, G, R (linear light)
  double gain = 1.0;                 ///< analogue gain: scales the noise
  double noise_sigma = 0.0;          ///< noise std dev in 8-bit levels at mid grey, gain 1
  double optics_blur_sigma = 0.0;    ///< Gaussian blur of the lens / demosaicing, px
  double vignetting = 0.0;           ///< light fall-off at the image corners (0.25 = 25 % less light)
  int jpeg_quality = 0;              ///< 1..100: JPEG round trip; 0 = none
  nlohmann::json to_json() const;
};

/// The simulated camera's user controls (the sim: source's Source controls, what a person turns
/// on a webcam), applied on top of a scene's own imaging settings by with_controls(). The
/// defaults change nothing.
struct SensorControls {
  double exposure_ev = 0;         ///< exposure compensation: linear light x 2^EV
  double gain_db = 0;             ///< analogue gain: signal and noise x 10^(dB/20)
  double white_balance_k = 6500;  ///< the light the camera corrects for; the scenes are lit at 6500 K
  static constexpr double kSceneLightK = 6500;
  bool operator==(const SensorControls&) const = default;
};

/// `p` as the controls change it: exposure x 2^EV and x the gain's factor; noise gain x the gain's
/// factor; white balance: red x (T / 6500)^0.9 and blue x (6500 / T)^0.9 (a camera told the light
/// is warmer than it is turns the picture blue, as a tungsten preset does in daylight).
ImagingParams with_controls(ImagingParams p, const SensorControls& c);

/// `base` with its camera settings drifting smoothly over the stream (auto exposure hunting,
/// white balance wandering warm / cool, gain riding up and down) at time `t_seconds` for a
/// stream seeded with `seed`. `amount` scales the swings: 1 = a hunting webcam (exposure
/// about +-29 %, red and blue gains +-9 %, gain +-37 %), 0 = steady.
ImagingParams drifted(const ImagingParams& base, uint64_t seed, double t_seconds, double amount);
/// The hand scenes' (glove, skin) webcam at time `t_seconds`: drifted() by 1 around gain 1.6
/// when `drift`, steady at gain 1 otherwise; noise=false: no noise, no optics blur and no
/// vignetting (else noise 2, optics blur 0.65 px, vignetting 25 %).
ImagingParams drifting_imaging(uint64_t seed, double t_seconds, bool drift, bool noise);
/// drifting_imaging at a drift level: 0 steady, 1 as drift=true, 2 = 1 plus a light whose
/// colour temperature swings between about 4000 K and 9500 K (two seeded sines, periods 19 s
/// and 7 s; the camera still corrects for 6500 K) and auto exposure jumping by whole EV steps
/// (-1, 0 or +1 EV held for 4-9 s each, seeded): the harsh room of `sim:glove?drift=2`.
ImagingParams drifting_imaging(uint64_t seed, double t_seconds, int drift_level, bool noise);
/// drift=2's light at time t: colour temperature in kelvin and exposure step in EV.
double drift2_kelvin(uint64_t seed, double t_seconds);
int drift2_ev(uint64_t seed, double t_seconds);

/// Applies the chain in place. Reuses internal buffers and a noise table drawn once from the
/// constructor's seed (per frame the table is read at an offset drawn from `frame_seed`).
class Imager {
 public:
  explicit Imager(uint64_t seed);
  void apply(cv::Mat& bgr, const ImagingParams& p, uint64_t frame_seed);

 private:
  void jpeg(cv::Mat& bgr, int quality);
  std::vector<int8_t> noise_;   ///< ~N(0, 32^2), clipped to +-127
  std::vector<uint8_t> noisy_;  ///< per frame: level x draw -> noisy level
  cv::Mat vignette_;            ///< CV_16UC3 gain * 256 (gamma-encoded), cached per size/strength
  double vignette_strength_ = -1;
  std::vector<uint8_t> jpeg_;
};

/// Blur lengths below this (px) are not worth drawing: motion_blur leaves the image alone.
inline constexpr double kMinMotionBlurPx = 1.5;

/// Motion blur of the pixels where `layer_mask` != 0 (the moving object, already drawn into
/// `color`) over `still` (the same image without the object): a box blur of `length_px`
/// along `direction` applied to the object's premultiplied colour and coverage, composited
/// over the still background. Only the object's bounding box (grown by the blur) is touched;
/// nothing happens under kMinMotionBlurPx of blur.
void motion_blur(cv::Mat& color, const cv::Mat& still, const cv::Mat& layer_mask, cv::Point2d direction,
                 double length_px);

}  // namespace handsight::sim
