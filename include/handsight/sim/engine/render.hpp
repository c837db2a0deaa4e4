#pragma once
// The simulator's one ray-caster: spheres, capsules and ellipsoids with a z-buffer, through a
// CameraModel with its lens distortion; every scene draws through it. Each pixel is shaded from its own (undistorted)
// viewing ray, computed once per camera with cv::undistortPoints, so the pixels agree with CameraModel::project() (the
// projection the truth uses) to the precision of that inversion (well under 0.05 px for the
// distortions the scenes use). Only each primitive's bounding box is visited.
//
// Output buffers (RenderTarget): colour BGR (Lambert shading + optional specular), depth in mm
// along the camera z axis (float, 0 = nothing drawn, like Frame::depth), and a per-pixel label
// (uint8, 0 = background) that says which part / patch a pixel shows.
//
// Typical use (one camera; call again with another Rasterizer for a stereo rig's right view):
//   Rasterizer r(cam);  RenderTarget t;  r.clear(t, background);
//   draw_hand(r, t, HandModel(subject).pose(hand_pose("fist"), where), HandAppearance::skin(2));
#include <functional>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "handsight/geometry/camera_model.hpp"
#include "handsight/sim/glove.hpp"
#include "handsight/sim/hand.hpp"

namespace handsight::sim {

struct RenderTarget {
  cv::Mat color;  ///< CV_8UC3 BGR
  cv::Mat depth;  ///< CV_32FC1, mm along camera z; 0 = nothing drawn
  cv::Mat label;  ///< CV_8UC1, 0 = background
};

/// What a primitive looks like.
struct Surface {
  cv::Vec3f bgr{200, 200, 200};  ///< albedo, 0..255 per channel
  uint8_t label = 1;
  float specular = 0.f;  ///< strength of a Blinn highlight (0 = matte)
  float emissive = 0.f;  ///< 0 = lit by the light; 1 = glows at its own colour (an LED)
  /// Smooth-shading hint (of the primitive's own surface; decals inherit it): the normal is
  /// pulled towards +-flatten_axis by `flatten`, so a slab built of several capsules (the
  /// palm) shades, and takes decals, as one smooth surface.
  cv::Vec3f flatten_axis{0, 0, 0};
  float flatten = 0.f;
};

/// A surface patch painted on primitives: points of the surface within `radius` of `center`
/// whose normal satisfies dot(n, normal) >= min_cos take `surface` instead (first match wins).
/// normal = 0 and min_cos = -2 make a band around a joint.
struct Decal {
  cv::Vec3d center;
  double radius = 0;
  cv::Vec3d normal{0, 0, 0};
  double min_cos = -2;
  Surface surface;
};

/// Per-pixel surface of a textured primitive: gets the hit point in the primitive's own frame
/// (mm) and may change the pixel's copy of the primitive's Surface (albedo, emissive, ...).
using Texture = std::function<void(const cv::Vec3d& local, Surface& s)>;

/// One directional light plus ambient, camera frame.
struct Lighting {
  cv::Vec3d direction{-0.35, -0.55, -0.75};  ///< from the surface towards the light (normalised on use)
  double ambient = 0.38;
  double diffuse = 0.72;
  cv::Vec3d tint{1, 1, 1};  ///< per channel B, G, R
};

class Rasterizer {
 public:
  /// Precomputes the viewing ray of every pixel of `camera` (a few ms at 640x480).
  explicit Rasterizer(const CameraModel& camera);
  const CameraModel& camera() const { return cam_; }
  cv::Size size() const { return cam_.size; }
  /// Unit viewing ray of pixel (x, y) (its centre), camera frame.
  const cv::Vec3f& ray(int x, int y) const { return rays_.at<cv::Vec3f>(y, x); }
  /// The camera-frame point seen at pixel (x, y) at depth `z` (mm along the camera z axis).
  cv::Point3d point_at(int x, int y, double z) const {
    const cv::Vec3f& d = ray(x, y);
    const double k = z / d[2];
    return {d[0] * k, d[1] * k, d[2] * k};
  }
  void set_lighting(const Lighting& l);
  const Lighting& lighting() const { return light_; }

  /// Sizes the target to the camera and resets it: colour = background (resized copy if its
  /// size differs; black if empty), depth = 0, label = 0. Reuses the target's buffers.
  void clear(RenderTarget& t, const cv::Mat& background = {}) const;
  /// Pixel bounding box (clipped to the image) of a sphere; empty when behind the camera.
  cv::Rect bounds(const cv::Point3d& center, double radius) const;
  void sphere(RenderTarget& t, const cv::Point3d& center, double radius, const Surface& s,
              std::span<const Decal> decals = {}) const;
  void capsule(RenderTarget& t, const cv::Point3d& a, const cv::Point3d& b, double radius, const Surface& s,
               std::span<const Decal> decals = {}) const;
  /// An ellipsoid with semi-axes `radii` (mm, its own x y z) rotated by R (own frame -> camera)
  /// about `center`; `texture` (optional) sees the hit point in the ellipsoid's own frame.
  /// Nothing is drawn when the camera is inside it.
  void ellipsoid(RenderTarget& t, const cv::Matx33d& R, const cv::Point3d& center, const cv::Vec3d& radii,
                 const Surface& s, const Texture& texture = {}) const;

 private:
  template <class Hit>
  void fill(RenderTarget& t, cv::Rect box, const Surface& s, std::span<const Decal> decals, const Texture* texture,
            const cv::Matx33d& to_local, const cv::Vec3d& origin, Hit hit) const;
  CameraModel cam_;
  cv::Mat rays_;  ///< CV_32FC3 unit viewing ray per pixel
  Lighting light_;
  cv::Vec3d light_dir_;
};

/// Skin tones: albedo BGR with a name ("light", "fair", "medium", "olive", "brown", "dark").
struct SkinTone {
  std::string name;
  cv::Vec3b bgr;
};
const std::vector<SkinTone>& skin_tones();

/// How a posed hand looks: bare skin or a white glove with coloured patches (glove.hpp).
struct HandAppearance {
  cv::Vec3b base{235, 238, 240};  ///< skin albedo or the glove's white
  cv::Vec3b palm_side{0, 0, 0};   ///< palm-side tint for bare skin (0,0,0 = same as base)
  bool glove = false;
  std::vector<GloveColor> patches;  ///< glove: palette; colour i goes on glove_patch_sites()[i]
  bool forearm = true;
  cv::Vec3b sleeve{95, 80, 70};  ///< forearm colour beyond the glove cuff / wrist
  bool bare_forearm = false;     ///< skin: forearm shows skin (no sleeve)
  float specular = 0.08f;
  int led_keypoint = -1;  ///< >= 0: a glowing LED sphere on that keypoint
  cv::Vec3b led_bgr{255, 255, 255};
  double led_radius = 3.5;

  static HandAppearance skin(int tone_index);  ///< throws InputError for a bad index
  static HandAppearance gloved(const std::vector<GloveColor>& palette = default_glove_palette());
};

/// Label layout of a drawn hand: label_base + part (HandPart, 0..16), label_base + kLabelPatch
/// + i for glove patch i, label_base + kLabelLed for the LED. Up to 7 hands per image with
/// label_base = 1 + 32 * hand.
inline constexpr int kLabelPatch = 18;
inline constexpr int kLabelLed = 31;
inline constexpr int kLabelsPerHand = 32;

/// Draws a posed hand (capsules + patches) into `t`. label_base in 1..225.
void draw_hand(const Rasterizer& r, RenderTarget& t, const PosedHand& hand, const HandAppearance& look,
               int label_base = 1);

/// Pixels (CV_8UC1 255) of the hand drawn with `label_base`: all its labels, or without the
/// forearm / sleeve (the hand proper) when with_forearm is false.
cv::Mat hand_mask(const cv::Mat& label, int label_base, bool with_forearm = true);

}  // namespace handsight::sim
