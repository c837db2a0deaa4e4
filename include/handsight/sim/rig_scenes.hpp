#pragma once
// Shared parts of the rig scenes (mocap, desk, board, depth): one camera of a scene with its
// view, hand rasteriser, sensor noise bank and backdrop, plus the scene factories that
// src/sim/scenes.cpp lists.
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "handsight/sim/hand.hpp"
#include "handsight/sim/render.hpp"
#include "handsight/sim/rig_view.hpp"
#include "handsight/sim/scene.hpp"

namespace handsight::sim {

/// One camera of a rig scene. `from_world` maps world (left camera frame) points into this
/// camera's frame.
struct RigCamera {
  View view;
  RigidPose from_world;
  SensorPipeline sensor;
  /// What begin() starts each frame from (colour, z in mm with 0 = nothing, label).
  cv::Mat bg_color, bg_z, bg_label;

  void init(const CameraModel& cam, const RigidPose& from_world_pose, uint64_t noise_seed);
  const Rasterizer& raster() const { return *raster_; }
  void set_lighting(const Lighting& l) { raster_->set_lighting(l); }
  /// A photo on a fronto-parallel wall `distance_mm` along the world z axis, 2*distance wide.
  void set_backdrop(const cv::Mat& photo, double distance_mm, double brightness, const cv::Vec3f& tint);
  /// Starts a frame: buffers = backdrop.
  void begin();
  /// Applies the sensor model to the colour image.
  void finish(const SensorModel& m, cv::RNG& rng);

  cv::Point2d project_world(const cv::Point3d& X) const { return view.camera().project(from_world.apply(X)); }
  cv::Point2d project_world(const cv::Vec3d& X) const { return project_world(to_point(X)); }
  /// True when X projects inside the image and the rendered surface there is not more than
  /// `tolerance_mm` in front of it (call after rendering).
  bool sees(const cv::Point3d& X, double tolerance_mm = 25) const;
  /// Bounding box of the pixels with labels in [lo, hi] (empty if none).
  cv::Rect label_bounds(int lo, int hi) const;

 private:
  std::optional<Rasterizer> raster_;
};

/// Hand frame -> camera rotation for a hand whose fingers point along `finger_dir` with the
/// palm facing `palm_dir` (orthogonalised), per hand.hpp's hand frame (fingers -y, palm -z,
/// thumb +x for a right hand; the left hand's mirroring is the model's business).
cv::Matx33d hand_rotation(const cv::Vec3d& finger_dir, const cv::Vec3d& palm_dir);
/// Placement with rotation R that puts keypoint `keypoint` of `pose` exactly at `target`.
HandTransform place_keypoint(const HandModel& model, const HandPose& pose, const cv::Matx33d& R,
                             const cv::Point3d& target, int keypoint = 8);

/// The rest of the arm beyond the hand model's forearm capsule (which is 260 mm long): a
/// sleeve `length_mm` further along the forearm, so arms leave the image instead of ending
/// in mid-air. Shaded with the rasteriser's lighting. No-op without a forearm capsule.
void draw_arm_beyond(View& v, const Rasterizer& r, const PosedHand& hand, const cv::Vec3b& sleeve, double length_mm = 600);

/// [[x,y,z] * 21] of a posed hand.
nlohmann::json keypoints_json(const PosedHand& h);

std::unique_ptr<Scene> make_mocap_scene(const SceneOptions& o);
std::unique_ptr<Scene> make_desk_scene(const SceneOptions& o);
std::unique_ptr<Scene> make_board_scene(const SceneOptions& o);
std::unique_ptr<Scene> make_depth_scene(const SceneOptions& o);

}  // namespace handsight::sim
