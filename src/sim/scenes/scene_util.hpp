#pragma once
// Option parsing and helpers shared by the scenes. Options are read from SceneOptions::spec;
// errors are InputErrors naming the scene (spec.arg), the option and its value.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "../engine/random.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/source.hpp"
#include "handsight/geometry/camera_model.hpp"
#include "handsight/sim/engine/imaging.hpp"
#include "handsight/sim/engine/render.hpp"
#include "handsight/sim/engine/rig.hpp"
#include "handsight/sim/hand.hpp"

namespace handsight::sim::util {

/// Tremor: small joint-angle jitter every frame (sigma 0.8 deg abduction, 1.2 deg flexion),
/// kept within the joint limits. Draws 4 normals per finger, in finger order.
inline HandPose with_tremor(const HandPose& pose, std::mt19937_64& rng) {
  HandPose jittered = pose;
  for (auto& f : jittered.fingers) {
    f.abduction += 0.8 * rnd::normal(rng);
    for (auto& a : f.flex) a += 1.2 * rnd::normal(rng);
  }
  return clamp_to_limits(jittered);
}

/// Throws InputError for an option key the scene does not know (frames/seed/width/height are
/// always allowed).
inline void check_options(const SourceSpec& spec, std::vector<std::string> known) {
  for (const char* k : {"frames", "seed", "width", "height"}) known.emplace_back(k);
  for (const auto& [k, v] : spec.options)
    if (std::find(known.begin(), known.end(), k) == known.end()) {
      std::string list;
      for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
      throw InputError("sim:" + spec.arg + ": unknown option '" + k + "' (known: " + list + ")");
    }
}

[[noreturn]] inline void bad_option(const SourceSpec& spec, const std::string& key, const std::string& must) {
  throw InputError("sim:" + spec.arg + ": option '" + key + "=" + spec.option(key, "") + "' must be " + must);
}

inline bool flag(const SourceSpec& spec, const std::string& key, bool fallback) {
  const std::string v = spec.option(key, fallback ? "1" : "0");
  if (v == "1" || v == "true" || v == "on" || v == "yes") return true;
  if (v == "0" || v == "false" || v == "off" || v == "no") return false;
  bad_option(spec, key, "0 or 1");
}

/// An integer option within [lo, hi].
inline int integer(const SourceSpec& spec, const std::string& key, int fallback, int lo, int hi) {
  const double v = spec.option_number(key, fallback);
  if (v != std::floor(v) || v < lo || v > hi)
    bad_option(spec, key, "an integer in " + std::to_string(lo) + ".." + std::to_string(hi));
  return static_cast<int>(v);
}

/// A number option within [lo, hi].
inline double number(const SourceSpec& spec, const std::string& key, double fallback, double lo, double hi) {
  const double v = spec.option_number(key, fallback);
  if (!(v >= lo && v <= hi)) bad_option(spec, key, cv::format("within %g..%g", lo, hi));
  return v;
}

/// The rig scenes' (mocap, desk, board, depth) camera options: noise=SIGMA (grey levels at
/// mid grey), gain=G (brightens the image and scales the noise), jpeg=QUALITY (0 = off).
struct RigSensor {
  double noise = 2, gain = 1;
  int jpeg = 0;
  /// The imaging chain's settings at `t_seconds` for camera `camera` of a stream: no optics
  /// blur or vignetting, drifted() by 0.25 (exposure about +-7 %, red and blue gains +-2 %).
  ImagingParams at(uint64_t seed, int camera, double t_seconds) const {
    ImagingParams p;
    p.exposure = gain;
    p.gain = gain;
    p.noise_sigma = noise;
    p.jpeg_quality = jpeg;
    return drifted(p, seed + static_cast<uint64_t>(camera), t_seconds, 0.25);
  }
};
inline RigSensor rig_sensor(const SourceSpec& spec, double noise, double gain = 1) {
  RigSensor r;
  r.noise = number(spec, "noise", noise, 0, 50);
  r.jpeg = integer(spec, "jpeg", 0, 0, 100);
  r.gain = number(spec, "gain", gain, 0.1, 8);
  return r;
}

/// The webcam-realism switches the hand scenes (glove, skin) share: glove-coloured / skin-coloured
/// clutter, lighting and white-balance drift, sensor noise, motion blur (all on by default), and
/// JPEG quality (0 = off, else 1..100).
struct ImagingSwitches {
  bool clutter = true, drift = true, noise = true, blur = true;
  int drift_level = 1;  ///< drift=2: also colour-temperature swings and +-1 EV exposure steps
  int jpeg = 0;
};

inline ImagingSwitches imaging_switches(const SourceSpec& spec) {
  ImagingSwitches w;
  w.clutter = flag(spec, "clutter", w.clutter);
  if (spec.option("drift", "1") == "2") {
    w.drift_level = 2;
  } else {
    w.drift = flag(spec, "drift", w.drift);
    w.drift_level = w.drift ? 1 : 0;
  }
  w.noise = flag(spec, "noise", w.noise);
  w.blur = flag(spec, "blur", w.blur);
  w.jpeg = integer(spec, "jpeg", w.jpeg, 0, 100);
  return w;
}

inline std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t p = s.find(sep, start);
    out.push_back(s.substr(start, p == std::string::npos ? std::string::npos : p - start));
    if (p == std::string::npos) break;
    start = p + 1;
  }
  return out;
}

/// The simulated webcam: 640x480-like field of view (62 deg horizontal) with mild barrel
/// distortion, like a cheap USB camera.
inline CameraModel webcam(cv::Size size) {
  CameraModel c = CameraModel::from_hfov(size, 62);
  c.dist = {-0.08, 0.03, 0.0006, -0.0004, 0.0};
  return c;
}

/// The truth both hand scenes give for a hand seen by `cam`: side, center (palm centre,
/// pixels), scale (pixels per 100 mm at the palm), keypoints2d, keypoints3d, fingertips3d.
/// `in_frame` is set to whether all 21 keypoints project inside an image of `size`.
inline nlohmann::json hand_truth(const CameraModel& cam, cv::Size size, const PosedHand& hand, bool& in_frame) {
  nlohmann::json kp2 = nlohmann::json::array(), kp3 = nlohmann::json::array(), tips = nlohmann::json::array();
  in_frame = true;
  for (int i = 0; i < kHandKeypoints; ++i) {
    const cv::Point2d p = cam.project(hand.keypoints[i]);
    kp2.push_back(jxy(p));
    kp3.push_back(jxyz(hand.keypoints[i]));
    in_frame = in_frame && p.x >= 0 && p.y >= 0 && p.x <= size.width - 1 && p.y <= size.height - 1;
  }
  for (int t : kFingertipKeypoints) tips.push_back(jxyz(hand.keypoints[t]));
  return {{"side", to_string(hand.side)},
          {"center", jxy(cam.project(hand.palm_center))},
          {"scale", cam.fx() * 100.0 / hand.palm_center.z},
          {"keypoints2d", kp2},
          {"keypoints3d", kp3},
          {"fingertips3d", tips}};
}

/// The rig scenes' skin=0..5 option (default: from the seed).
inline int skin_tone_option(const SourceSpec& spec, uint64_t seed) {
  const int n = static_cast<int>(skin_tones().size());
  return integer(spec, "skin", static_cast<int>(seed % n), 0, n - 1);
}

inline double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

}  // namespace handsight::sim::util
