#pragma once
// Helpers for the simulator tests: open a scene from a spec string, read its camera back.
#include <memory>
#include <string>

#include <opencv2/imgproc.hpp>

#include "handsight/core/source.hpp"
#include "handsight/geometry/camera_model.hpp"
#include "handsight/sim/scene.hpp"

namespace simtest {

inline std::unique_ptr<handsight::sim::Scene> open_scene(const std::string& spec_text) {
  const auto spec = handsight::SourceSpec::parse(spec_text);
  handsight::sim::SceneOptions o;
  o.spec = spec;
  o.frames = static_cast<int64_t>(spec.option_number("frames", 300));
  o.seed = static_cast<uint64_t>(spec.option_number("seed", 1));
  o.size = {static_cast<int>(spec.option_number("width", 640)), static_cast<int>(spec.option_number("height", 480))};
  return handsight::sim::find_scene(spec.arg).create(o);
}

/// Frame `i` of a scene, rendered alone.
inline handsight::Frame render(handsight::sim::Scene& s, int64_t i) {
  handsight::Frame f;
  s.render(i, f);
  return f;
}

inline handsight::CameraModel camera_of(const handsight::sim::Scene& s) {
  cv::FileStorage w(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  s.write_camera(w);
  const std::string text = w.releaseAndGetString();
  cv::FileStorage r(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  return handsight::CameraModel::read(r.root(), "", "scene camera");
}

inline int hue_of(cv::Vec3b bgr) {
  cv::Mat px(1, 1, CV_8UC3, cv::Scalar(bgr[0], bgr[1], bgr[2])), hsv;
  cv::cvtColor(px, hsv, cv::COLOR_BGR2HSV);
  return hsv.at<cv::Vec3b>(0, 0)[0];
}
inline int hue_distance(int a, int b) {
  const int d = std::abs(a - b);
  return std::min(d, 180 - d);
}

}  // namespace simtest
