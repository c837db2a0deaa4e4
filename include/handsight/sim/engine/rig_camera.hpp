#pragma once
// One camera of a rig scene (mocap, desk, board, depth): its ray-caster and render target,
// its imaging chain and backdrop, plus the hand placement helpers those scenes share.
#include <functional>
#include <optional>

#include <nlohmann/json.hpp>

#include "handsight/sim/engine/imaging.hpp"
#include "handsight/sim/engine/render.hpp"
#include "handsight/sim/engine/rig.hpp"
#include "handsight/sim/hand.hpp"

namespace handsight::sim {

/// One camera of a rig scene. `from_world` maps world (left camera frame) points into this
/// camera's frame.
struct RigCamera {
  RenderTarget target;
  RigidPose from_world;
  /// What begin() starts each frame from (colour, z in mm with 0 = nothing, label).
  cv::Mat bg_color, bg_z, bg_label;

  /// `noise_seed` seeds the camera's imaging chain (its noise table).
  void init(const CameraModel& cam, const RigidPose& from_world_pose, uint64_t noise_seed);
  const Rasterizer& raster() const { return *raster_; }
  const CameraModel& camera() const { return raster_->camera(); }
  cv::Size size() const { return raster_->size(); }
  void set_lighting(const Lighting& l) { raster_->set_lighting(l); }
  /// A photo on a fronto-parallel wall `distance_mm` along the world z axis, 2*distance wide.
  void set_backdrop(const cv::Mat& photo, double distance_mm, double brightness, const cv::Vec3f& tint);
  /// Starts a frame: buffers = backdrop.
  void begin();
  /// Draws a posed hand (camera frame) with the arm beyond its forearm, motion-blurred by
  /// `motion_px` (image displacement during the exposure) over what was drawn before.
  /// `before_blur` (optional) runs on the drawn hand before the blur (extra lighting).
  void draw_moving_hand(const PosedHand& hand, const HandAppearance& look, cv::Point2d motion_px,
                        const std::function<void()>& before_blur = {});
  /// Applies the imaging chain to the colour image (`frame_seed`: frame_seed(seed, index)).
  void finish(const ImagingParams& p, uint64_t frame_seed);

  cv::Point2d project_world(const cv::Point3d& X) const { return camera().project(from_world.apply(X)); }
  cv::Point2d project_world(const cv::Vec3d& X) const { return project_world(to_point(X)); }
  /// True when X projects inside the image and the rendered surface there is not more than
  /// `tolerance_mm` in front of it (call after rendering).
  bool sees(const cv::Point3d& X, double tolerance_mm = 25) const;
  /// Bounding box of the pixels with labels in [lo, hi] (empty if none).
  cv::Rect label_bounds(int lo, int hi) const;

 private:
  std::optional<Rasterizer> raster_;
  std::optional<Imager> imager_;
  cv::Mat still_;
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
/// in mid-air (label kLabelArm). No-op without a forearm capsule.
void draw_arm_beyond(const Rasterizer& r, RenderTarget& t, const PosedHand& hand, const cv::Vec3b& sleeve,
                     double length_mm = 600);

/// [[x,y,z] * 21] of a posed hand.
nlohmann::json keypoints_json(const PosedHand& h);

}  // namespace handsight::sim
