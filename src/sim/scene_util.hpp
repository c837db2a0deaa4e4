#pragma once
// Option parsing and truth helpers shared by the hand scenes (glove, skin).
#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "handsight/core/error.hpp"
#include "handsight/core/source.hpp"
#include "handsight/geometry/camera_model.hpp"
#include "handsight/sim/hand.hpp"
#include "sim_random.hpp"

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
inline void check_options(const SourceSpec& spec, const std::string& scene, std::vector<std::string> known) {
  for (const char* k : {"frames", "seed", "width", "height"}) known.emplace_back(k);
  for (const auto& [k, v] : spec.options)
    if (std::find(known.begin(), known.end(), k) == known.end()) {
      std::string list;
      for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
      throw InputError("sim:" + scene + ": unknown option '" + k + "' (known: " + list + ")");
    }
}

inline bool flag(const SourceSpec& spec, const std::string& scene, const std::string& key, bool fallback) {
  const std::string v = spec.option(key, fallback ? "1" : "0");
  if (v == "1" || v == "true" || v == "on" || v == "yes") return true;
  if (v == "0" || v == "false" || v == "off" || v == "no") return false;
  throw InputError("sim:" + scene + ": option " + key + "=" + v + " must be 0 or 1");
}

inline int integer(const SourceSpec& spec, const std::string& scene, const std::string& key, int fallback, int lo, int hi) {
  const double v = spec.option_number(key, fallback);
  if (v != static_cast<double>(static_cast<long long>(v)) || v < lo || v > hi)
    throw InputError("sim:" + scene + ": option " + key + " must be an integer within " + std::to_string(lo) + ".." +
                     std::to_string(hi));
  return static_cast<int>(v);
}

/// The webcam-realism switches the hand scenes (glove, skin) share: glove-coloured / skin-coloured
/// clutter, lighting and white-balance drift, sensor noise, motion blur (all on by default), and
/// JPEG quality (0 = off, else 1..100).
struct ImagingSwitches {
  bool clutter = true, drift = true, noise = true, blur = true;
  int jpeg = 0;
};

inline ImagingSwitches imaging_switches(const SourceSpec& spec, const std::string& scene) {
  ImagingSwitches w;
  w.clutter = flag(spec, scene, "clutter", w.clutter);
  w.drift = flag(spec, scene, "drift", w.drift);
  w.noise = flag(spec, scene, "noise", w.noise);
  w.blur = flag(spec, scene, "blur", w.blur);
  w.jpeg = integer(spec, scene, "jpeg", w.jpeg, 0, 100);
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

inline nlohmann::json pt(const cv::Point2d& p) { return {p.x, p.y}; }
inline nlohmann::json pt(const cv::Point3d& p) { return {p.x, p.y, p.z}; }

inline double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

}  // namespace handsight::sim::util
