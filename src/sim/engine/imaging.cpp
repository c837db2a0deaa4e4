// The one imaging chain (see imaging.hpp).
#include "handsight/sim/engine/imaging.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"
#include "random.hpp"

namespace handsight::sim {

namespace {
double phase(uint64_t seed, int slot) {
  std::mt19937_64 g(seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(slot) * 0x94D049BB133111EBull + 0x51ED);
  return 6.283185307179586 * rnd::u01(g);
}
constexpr double kTwoPi = 6.283185307179586;
}  // namespace

nlohmann::json ImagingParams::to_json() const {
  return {{"exposure", exposure},
          {"white_balance", {white_balance[0], white_balance[1], white_balance[2]}},
          {"gain", gain},
          {"noise_sigma", noise_sigma * gain},
          {"optics_blur_sigma", optics_blur_sigma},
          {"vignetting", vignetting},
          {"jpeg_quality", jpeg_quality}};
}

ImagingParams with_controls(ImagingParams p, const SensorControls& c) {
  const double g = std::pow(10.0, c.gain_db / 20.0);
  p.exposure *= std::exp2(c.exposure_ev) * g;
  p.gain *= g;
  const double t = c.white_balance_k / SensorControls::kSceneLightK;
  p.white_balance[2] *= std::pow(t, 0.9);   // red
  p.white_balance[0] *= std::pow(t, -0.9);  // blue
  return p;
}

ImagingParams drifted(const ImagingParams& base, uint64_t seed, double t, double amount) {
  ImagingParams p = base;
  if (amount <= 0) return p;
  // Auto exposure hunting (slow swing plus a faster wobble), white balance drifting towards
  // warm / cool, gain riding up and down.
  p.exposure *= 1.0 + amount * (0.22 * std::sin(kTwoPi * t / 11.0 + phase(seed, 0)) +
                                0.07 * std::sin(kTwoPi * t / 3.7 + phase(seed, 1)));
  p.white_balance[0] *= 1.0 + amount * 0.09 * std::sin(kTwoPi * t / 13.0 + phase(seed, 2));
  p.white_balance[2] *= 1.0 + amount * 0.09 * std::sin(kTwoPi * t / 17.0 + phase(seed, 3));
  p.gain *= 1.0 + amount * 0.375 * std::sin(kTwoPi * t / 19.0 + phase(seed, 4));
  return p;
}

ImagingParams drifting_imaging(uint64_t seed, double t, bool drift, bool noise) {
  ImagingParams p;
  if (drift) p.gain = 1.6;
  if (noise) {
    p.noise_sigma = 2.0;
    p.optics_blur_sigma = 0.65;
    p.vignetting = 0.25;
  }
  return drifted(p, seed, t, drift ? 1.0 : 0.0);
}

double drift2_kelvin(uint64_t seed, double t) {
  // 6500 K +- ~2800 K: between warm indoor bulbs and an overcast window.
  const double s =
      0.8 * std::sin(kTwoPi * t / 19.0 + phase(seed, 5)) + 0.2 * std::sin(kTwoPi * t / 7.0 + phase(seed, 6));
  return s < 0 ? 6500 + 2500 * s : 6500 + 3000 * s;
}

int drift2_ev(uint64_t seed, double t) {
  // Holds of 4-9 s, each at -1, 0 or +1 EV (seeded per hold), switching abruptly.
  double start = 0;
  for (uint64_t k = 0;; ++k) {
    const uint64_t h = (seed + 1) * 0x9E3779B97F4A7C15ull ^ (k + 1) * 0xD1B54A32D192ED03ull;
    const uint64_t m = (h ^ (h >> 29)) * 0xBF58476D1CE4E5B9ull;
    const double len = 4.0 + 5.0 * static_cast<double>((m >> 11) % 1000) / 1000.0;
    if (t < start + len || k > 100000) return k == 0 ? 0 : static_cast<int>((m >> 40) % 3) - 1;
    start += len;
  }
}

ImagingParams drifting_imaging(uint64_t seed, double t, int drift_level, bool noise) {
  ImagingParams p = drifting_imaging(seed, t, drift_level > 0, noise);
  if (drift_level < 2) return p;
  // The light's colour seen by a camera balanced for 6500 K: warmer light -> redder picture.
  const double k = 6500.0 / drift2_kelvin(seed, t);
  p.white_balance[2] *= std::pow(k, 0.9);   // red
  p.white_balance[0] *= std::pow(k, -0.9);  // blue
  p.exposure *= std::exp2(drift2_ev(seed, t));
  return p;
}

Imager::Imager(uint64_t seed) {
  // 2^21 draws of N(0, 32^2): enough to read a 640x480x3 frame at a random offset.
  std::mt19937_64 g(seed ^ 0xA5A5F00DCAFEull);
  noise_.resize(size_t{1} << 21);
  for (auto& v : noise_) v = static_cast<int8_t>(std::clamp(std::lround(32.0 * rnd::normal(g)), -127L, 127L));
}

void Imager::apply(cv::Mat& bgr, const ImagingParams& p, uint64_t frame_seed) {
  if (bgr.type() != CV_8UC3) throw InputError("imager: image must be 8-bit BGR");
  if (p.optics_blur_sigma > 0) cv::GaussianBlur(bgr, bgr, cv::Size(3, 3), p.optics_blur_sigma);
  // Tone curve per channel in linear light (sRGB-like gamma 2.2), then noise whose std dev
  // grows with the signal (shot noise) and with gain.
  cv::Mat lut(1, 256, CV_8UC3);
  for (int c = 0; c < 3; ++c)
    for (int v = 0; v < 256; ++v) {
      const double lin = std::pow(v / 255.0, 2.2) * p.exposure * p.white_balance[c];
      lut.at<cv::Vec3b>(0, v)[c] =
          static_cast<uint8_t>(std::clamp(std::lround(255.0 * std::pow(std::min(lin, 1.0), 1 / 2.2)), 0L, 255L));
    }
  cv::LUT(bgr, lut, bgr);
  const double s0 = p.noise_sigma * p.gain;
  const bool noisy = s0 > 0, vig = p.vignetting > 0;
  if (!noisy && !vig) {
    jpeg(bgr, p.jpeg_quality);
    return;
  }
  const size_t count = bgr.total() * 3;
  const int8_t* nz = nullptr;
  if (noisy) {
    if (noise_.size() < 2 * count) {  // frames larger than 640x480: grow the table
      std::mt19937_64 g(0xBADC0FFEEull + noise_.size());
      const size_t old = noise_.size();
      noise_.resize(2 * count);
      for (size_t i = old; i < noise_.size(); ++i)
        noise_[i] = static_cast<int8_t>(std::clamp(std::lround(32.0 * rnd::normal(g)), -127L, 127L));
    }
    nz = noise_.data() + static_cast<size_t>(frame_seed % (noise_.size() - count + 1));
    // noisy_[v * 256 + (n + 128)] = v plus draw n (~N(0, 32^2)) scaled to the std dev at level v.
    noisy_.resize(256 * 256);
    for (int v = 0; v < 256; ++v) {
      const int sig = static_cast<int>(std::lround(8.0 * s0 * std::sqrt(0.3 + 0.7 * v / 128.0)));
      for (int n = -128; n < 128; ++n)
        noisy_[v * 256 + n + 128] = static_cast<uint8_t>(std::clamp(v + ((n * sig + 128) >> 8), 0, 255));
    }
  }
  if (vig && (vignette_.size() != bgr.size() || vignette_strength_ != p.vignetting)) {
    // cos^4-like fall-off: linear gain 1 - v * (r / r_corner)^2, gamma-encoded, 8.8 fixed
    // point, one entry per channel.
    vignette_.create(bgr.size(), CV_16UC3);
    vignette_strength_ = p.vignetting;
    const double cx = 0.5 * (bgr.cols - 1), cy = 0.5 * (bgr.rows - 1), rc2 = cx * cx + cy * cy;
    for (int y = 0; y < bgr.rows; ++y)
      for (int x = 0; x < bgr.cols; ++x) {
        const double r2 = ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / rc2;
        const auto g = static_cast<uint16_t>(std::lround(256.0 * std::pow(1.0 - p.vignetting * r2, 1 / 2.2)));
        vignette_.at<cv::Vec<uint16_t, 3>>(y, x) = {g, g, g};
      }
  }
  // One pass over the samples; the branches are hoisted out of the loop.
  auto pass = [&](auto with_vignette, auto with_noise) {
    const int n = bgr.cols * 3;
    for (int y = 0; y < bgr.rows; ++y) {
      uint8_t* row = bgr.ptr<uint8_t>(y);
      const uint16_t* vg = with_vignette ? vignette_.ptr<uint16_t>(y) : nullptr;
      const int8_t* nr = with_noise ? nz + static_cast<size_t>(y) * n : nullptr;
      for (int x = 0; x < n; ++x) {
        int o = row[x];
        if constexpr (with_vignette) o = (o * vg[x] + 128) >> 8;
        if constexpr (with_noise) o = noisy_[o * 256 + nr[x] + 128];
        row[x] = static_cast<uint8_t>(o);
      }
    }
  };
  if (vig && noisy)
    pass(std::true_type{}, std::true_type{});
  else if (vig)
    pass(std::true_type{}, std::false_type{});
  else
    pass(std::false_type{}, std::true_type{});
  jpeg(bgr, p.jpeg_quality);
}

void Imager::jpeg(cv::Mat& bgr, int quality) {
  if (quality <= 0) return;
  if (!cv::imencode(".jpg", bgr, jpeg_, {cv::IMWRITE_JPEG_QUALITY, std::clamp(quality, 1, 100)}))
    throw Error("imager: JPEG encoding failed");
  cv::imdecode(jpeg_, cv::IMREAD_COLOR, &bgr);
}
void motion_blur(cv::Mat& color, const cv::Mat& still, const cv::Mat& layer_mask, cv::Point2d direction,
                 double length) {
  if (length < kMinMotionBlurPx) return;
  CV_Assert(color.type() == CV_8UC3 && still.type() == CV_8UC3 && layer_mask.type() == CV_8UC1);
  const double n = std::hypot(direction.x, direction.y);
  if (n <= 0) return;
  const cv::Point2d d = direction * (1.0 / n);
  const cv::Rect obj = cv::boundingRect(layer_mask);
  if (obj.empty()) return;
  const int grow = static_cast<int>(std::ceil(length)) + 1;
  const cv::Rect image(0, 0, color.cols, color.rows);
  const cv::Rect roi = cv::Rect(obj.x - grow, obj.y - grow, obj.width + 2 * grow, obj.height + 2 * grow) & image;
  // Premultiplied layer (colour * coverage, coverage) in float.
  cv::Mat layer(roi.size(), CV_32FC4, cv::Scalar::all(0));
  for (int y = 0; y < roi.height; ++y) {
    const auto* c = color.ptr<cv::Vec3b>(roi.y + y) + roi.x;
    const auto* m = layer_mask.ptr<uint8_t>(roi.y + y) + roi.x;
    auto* l = layer.ptr<cv::Vec4f>(y);
    for (int x = 0; x < roi.width; ++x)
      if (m[x]) l[x] = cv::Vec4f(c[x][0], c[x][1], c[x][2], 1.f);
  }
  // Box blur along the motion: average of shifted copies.
  const int samples = std::max(2, static_cast<int>(std::ceil(length)) + 1);
  cv::Mat acc(roi.size(), CV_32FC4, cv::Scalar::all(0));
  for (int s = 0; s < samples; ++s) {
    const double f = (static_cast<double>(s) / (samples - 1) - 0.5) * length;
    const int dx = static_cast<int>(std::lround(d.x * f)), dy = static_cast<int>(std::lround(d.y * f));
    const cv::Rect dst = cv::Rect(dx, dy, roi.width, roi.height) & cv::Rect(0, 0, roi.width, roi.height);
    if (dst.empty()) continue;
    const cv::Rect src(dst.x - dx, dst.y - dy, dst.width, dst.height);
    cv::add(acc(dst), layer(src), acc(dst));
  }
  const float inv = 1.f / samples;
  for (int y = 0; y < roi.height; ++y) {
    auto* c = color.ptr<cv::Vec3b>(roi.y + y) + roi.x;
    const auto* b = still.ptr<cv::Vec3b>(roi.y + y) + roi.x;
    const auto* a = acc.ptr<cv::Vec4f>(y);
    for (int x = 0; x < roi.width; ++x) {
      const float cov = a[x][3] * inv;
      if (cov <= 0.f) {
        c[x] = b[x];
        continue;
      }
      for (int k = 0; k < 3; ++k) c[x][k] = cv::saturate_cast<uint8_t>(a[x][k] * inv + (1.f - cov) * b[x][k]);
    }
  }
}

}  // namespace handsight::sim
