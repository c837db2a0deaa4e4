#pragma once
// Ray-cast rendering base for the rig scenes (mocap, desk, board, depth): one View per
// camera holds the colour image, a z-buffer (camera-frame z in mm, 0 = nothing, as render.hpp) and a
// label image, plus a per-pixel table of undistorted rays so every primitive is drawn
// through the camera's real lens distortion (pixel -> ray -> surface), exactly consistent
// with CameraModel::project used for the truth.
#include <array>
#include <cstdint>
#include <functional>
#include <string>

#include <opencv2/core.hpp>

#include "handsight/geometry/camera_model.hpp"
#include "handsight/sim/scene.hpp"

namespace handsight::sim {

/// Labels of the rig scenes. Hands are drawn by the hand renderer (render.hpp) with
/// label_base = 1 + 32 * hand, so labels 1..64 are the two hands' parts; the rig's own
/// surfaces use 200 and up.
enum RigLabel : uint8_t {
  kLabelBackground = 0,
  kLabelHandFirst = 1,
  kLabelHandLast = 64,
  kLabelScreen = 200,
  kLabelTorso = 201,
  kLabelHead = 202,
  kLabelArm = 203,
};
inline bool is_hand_label(uint8_t l) { return l >= kLabelHandFirst && l <= kLabelHandLast; }
/// Which hand (0 or 1) a hand label belongs to.
inline int hand_of_label(uint8_t l) { return (l - 1) / 32; }

/// Rigid transform X' = R X + t.
struct RigidPose {
  cv::Matx33d R = cv::Matx33d::eye();
  cv::Vec3d t{0, 0, 0};
  cv::Vec3d apply(const cv::Vec3d& p) const { return R * p + t; }
  cv::Point3d apply(const cv::Point3d& p) const {
    const cv::Vec3d v = apply(cv::Vec3d(p.x, p.y, p.z));
    return {v[0], v[1], v[2]};
  }
  RigidPose inverse() const { return {R.t(), -(R.t() * t)}; }
  RigidPose operator*(const RigidPose& o) const { return {R * o.R, R * o.t + t}; }
};

/// Rotation from Euler angles in degrees, applied about x, then y, then z (R = Rz Ry Rx).
cv::Matx33d rig_rotation_deg(double rx, double ry, double rz);
/// Rotation taking the camera's +z axis onto `forward` with image-up roughly `up`.
cv::Matx33d look_rotation(const cv::Vec3d& forward, const cv::Vec3d& up);

inline cv::Point3d to_point(const cv::Vec3d& v) { return {v[0], v[1], v[2]}; }
inline cv::Vec3d to_vec(const cv::Point3d& p) { return {p.x, p.y, p.z}; }

/// One camera's render target.
class View {
 public:
  View() = default;
  explicit View(const CameraModel& cam) { reset(cam); }
  void reset(const CameraModel& cam);
  /// Clears colour to `bg`, z to 0 (nothing), labels to 0.
  void clear(const cv::Vec3b& bg = {0, 0, 0});

  const CameraModel& camera() const { return cam_; }
  cv::Size size() const { return cam_.size; }
  /// Undistorted ray (x/z, y/z) of pixel (x, y) — the pixel centre.
  const cv::Vec2f& ray(int x, int y) const { return rays_.at<cv::Vec2f>(y, x); }
  const cv::Mat& rays() const { return rays_; }  ///< CV_32FC2

  cv::Mat color;  ///< CV_8UC3 BGR
  cv::Mat z;      ///< CV_32FC1, camera-frame z in mm; 0 where nothing was drawn
  cv::Mat label;  ///< CV_8UC1 RigLabel / hand part labels

  /// Pixel rectangle (clipped to the image) that surely holds a sphere of `radius` mm at
  /// `centre` (camera frame); empty when it is behind the camera or outside the image.
  cv::Rect bounds_of_sphere(const cv::Point3d& centre, double radius) const;
  /// Same for a capsule (both end spheres' boxes joined before clipping).
  cv::Rect bounds_of_capsule(const cv::Point3d& a, const cv::Point3d& b, double radius) const;

 private:
  CameraModel cam_;
  cv::Mat rays_;
};

/// Surface colour callback: `local` is the hit point in the primitive's own frame (mm),
/// `normal` the unit surface normal in the camera frame. Returns BGR as floats 0..255.
using Shader = std::function<cv::Vec3f(const cv::Vec3d& local, const cv::Vec3d& normal)>;

/// An ellipsoid with semi-axes `radii` (mm) placed by `pose` (local -> camera frame).
struct Ellipsoid {
  RigidPose pose;
  cv::Vec3d radii{50, 50, 50};
};

/// A capsule: segment a-b (camera frame, mm) swept by a sphere of `radius`.
struct Capsule {
  cv::Point3d a, b;
  double radius = 30;
};

/// Ray-casts an ellipsoid into the view with z-test. Returns pixels written.
int draw_ellipsoid(View& v, const Ellipsoid& e, uint8_t label, const Shader& shade);
/// Ray-casts a capsule with z-test; `shade` gets `local` = hit point in camera frame.
int draw_capsule(View& v, const Capsule& c, uint8_t label, const Shader& shade);

/// Lambert shading of `albedo` (BGR 0..255) for a light from direction `to_light` (unit,
/// camera frame) with ambient fraction `ambient`.
cv::Vec3f lambert(const cv::Vec3f& albedo, const cv::Vec3d& normal, const cv::Vec3d& to_light, double ambient);

/// Per-pixel map from the camera to a plane: for each pixel, the plane coordinates
/// (u, v) of the ray's hit with the plane X = origin + u*axis_u + v*axis_v (axis units
/// are mm per plane unit), and its camera-frame z. Pixels whose ray misses (or hits
/// behind the camera) get u = v = -1e6 and z = 0. Maps are CV_32FC1 for cv::remap.
struct PlaneMap {
  cv::Mat u, v, z;
};
PlaneMap map_plane(const View& view, const cv::Point3d& origin, const cv::Vec3d& axis_u, const cv::Vec3d& axis_v);

/// Camera imperfections applied after rendering (issue 3 "Cameras"): exposure and gain
/// (with a slow white-balance drift), Gaussian sensor noise growing with gain, motion blur
/// of a moving region, and JPEG compression. All draws come from `rng` (deterministic).
struct SensorModel {
  double exposure = 1.0;      ///< multiplies the rendered radiance
  double gain = 1.0;          ///< further multiplier; noise grows with it
  cv::Vec3d white{1, 1, 1};   ///< per-channel BGR gains (white balance)
  double noise_sigma = 2.0;   ///< grey levels at gain 1
  int jpeg_quality = 0;       ///< 0 = no compression, else 1..100
};
/// A slow, deterministic drift of exposure and white balance over the stream: frame
/// `index` of a stream gets smooth sinusoidal changes of a few percent.
SensorModel drifted(const SensorModel& base, int64_t index, uint64_t stream_seed);
/// Applies a SensorModel to images of one size. The Gaussian noise comes from a bank
/// drawn once (deterministic in the seed) and read at a random offset per frame, so a
/// frame costs a lookup, not a million normal draws.
class SensorPipeline {
 public:
  SensorPipeline() = default;
  SensorPipeline(cv::Size size, uint64_t seed);
  /// Applies `m` to `bgr` (CV_8UC3 of the pipeline's size) in place.
  void apply(cv::Mat& bgr, const SensorModel& m, cv::RNG& rng) const;

 private:
  static constexpr int kMargin = 64;
  cv::Mat bank_;  ///< CV_16SC3, unit sigma * 16 (fixed point)
  mutable cv::Mat scratch_;
};
/// Blurs `rect` of `bgr` along image velocity `velocity_px` (pixels moved during the
/// exposure); nothing when the motion is under 1.5 px.
void motion_blur(cv::Mat& bgr, cv::Rect rect, cv::Point2d velocity_px);

/// A stereo rig for the scenes: two cameras of horizontal field of view `hfov_deg`, the
/// right one `baseline_mm` to the right of the left one, each turned inwards by
/// `toe_in_deg` (seed 003: "tilted slightly inward"), with their own slightly different
/// intrinsics and lens distortion (k1 k2 p1 p2 k3), fixed by `variant`.
StereoRig make_stereo_rig(cv::Size size, double hfov_deg, double baseline_mm, double toe_in_deg, int variant);
/// The rig's left -> right transform as a pose (X_r = R X_l + T).
inline RigidPose right_from_left(const StereoRig& rig) { return {rig.R, rig.T}; }
/// A photo from /usr/share/doc/opencv-doc/examples/data (SourceError naming it if missing).
cv::Mat load_sample_photo(const std::string& name);
/// Common sensor options of the rig scenes: noise=SIGMA, jpeg=QUALITY, gain=G.
SensorModel sensor_options(const SceneOptions& o, const SensorModel& defaults);

/// Reads an int option within [lo, hi] (InputError naming it otherwise).
int int_option(const SceneOptions& o, const std::string& key, int fallback, int lo, int hi);
double number_option(const SceneOptions& o, const std::string& key, double fallback, double lo, double hi);

/// JSON helpers for truth.
inline std::array<double, 2> jxy(const cv::Point2d& p) { return {p.x, p.y}; }
inline std::array<double, 3> jxyz(const cv::Point3d& p) { return {p.x, p.y, p.z}; }

/// Smooth value noise in [-1, 1]: deterministic in (seed, t), continuous in t.
double smooth_noise(uint64_t seed, double t);

}  // namespace handsight::sim
