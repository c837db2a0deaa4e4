#pragma once
// Simulator scenes. A Scene renders frame `index` on demand: everything random in a frame
// is drawn from an RNG seeded by (seed, index), so a given seed gives byte-identical frames
// and any frame can be rendered alone.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "handsight/core/frame.hpp"
#include "handsight/core/source.hpp"
#include "handsight/sim/engine/imaging.hpp"

namespace handsight::sim {

struct SceneOptions {
  int64_t frames = 300;     ///< stream length (sim:NAME?frames=N)
  uint64_t seed = 1;        ///< sim:NAME?seed=S
  cv::Size size{640, 480};  ///< sim:NAME?width=W&height=H
  SourceSpec spec;          ///< every option given, for scene-specific ones
};

class Scene {
 public:
  virtual ~Scene() = default;
  virtual FrameKind kind() const = 0;
  virtual double fps() const { return 30.0; }
  /// Renders frame `index` (0-based) into `out` (kind, images and truth; the caller sets
  /// index and timestamp). Must be deterministic in (options.seed, index).
  virtual void render(int64_t index, Frame& out) = 0;
  /// Camera parameters, written once as OpenCV FileStorage YAML like a real calibration
  /// (CameraModel / StereoRig keys), plus anything else fixed for the whole stream.
  virtual void write_camera(cv::FileStorage& fs) const = 0;

  /// The camera's user controls (exposure, gain, white balance): the source sets them between
  /// renders, and every scene passes its imaging settings through with_controls(p, controls()).
  void set_controls(const SensorControls& c) { controls_ = c; }
  const SensorControls& controls() const { return controls_; }

 private:
  SensorControls controls_;
};

struct SceneInfo {
  std::string name;
  std::string help;  ///< one line, options included
  std::function<std::unique_ptr<Scene>(const SceneOptions&)> create;
};

/// Every scene, in display order (src/sim/scenes/registry.cpp holds the list).
const std::vector<SceneInfo>& scenes();
/// Throws InputError for an unknown name (listing the known ones).
const SceneInfo& find_scene(const std::string& name);

/// Deterministic 64-bit seed for frame `index` of a stream seeded with `seed`.
uint64_t frame_seed(uint64_t seed, int64_t index);

}  // namespace handsight::sim
