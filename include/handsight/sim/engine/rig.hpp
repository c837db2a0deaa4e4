#pragma once
// Rig geometry shared by the rig scenes (mocap, desk, board, depth): rigid poses, rotations,
// the labels of rig surfaces, planes mapped per pixel through a camera's rays, and the
// stereo rigs the scenes look through.
#include <array>
#include <cstdint>

#include <opencv2/core.hpp>

#include "handsight/geometry/camera_model.hpp"
#include "handsight/sim/engine/render.hpp"

namespace handsight::sim {

/// Labels of the rig scenes. Hands are drawn by draw_hand (render.hpp) with label_base =
/// 1 + 32 * hand, so labels 1..64 are the two hands' parts; the rig's own surfaces use 200
/// and up.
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

/// Per-pixel map from the camera to a plane: for each pixel, the plane coordinates
/// (u, v) of the ray's hit with the plane X = origin + u*axis_u + v*axis_v (axis units
/// are mm per plane unit), and its camera-frame z. Pixels whose ray misses (or hits
/// behind the camera) get u = v = -1e6 and z = 0. Maps are CV_32FC1 for cv::remap.
struct PlaneMap {
  cv::Mat u, v, z;
};
PlaneMap map_plane(const Rasterizer& camera, const cv::Point3d& origin, const cv::Vec3d& axis_u,
                   const cv::Vec3d& axis_v);

/// A stereo rig for the scenes: two cameras of horizontal field of view `hfov_deg`, the
/// right one `baseline_mm` to the right of the left one, each turned inwards by
/// `toe_in_deg` (seed 003: "tilted slightly inward"), with their own slightly different
/// intrinsics and lens distortion (k1 k2 p1 p2 k3), fixed by `variant`.
StereoRig make_stereo_rig(cv::Size size, double hfov_deg, double baseline_mm, double toe_in_deg, int variant);
/// The rig's left -> right transform as a pose (X_r = R X_l + T).
inline RigidPose right_from_left(const StereoRig& rig) { return {rig.R, rig.T}; }

/// JSON-ready coordinates for truth.
inline std::array<double, 2> jxy(const cv::Point2d& p) { return {p.x, p.y}; }
inline std::array<double, 3> jxyz(const cv::Point3d& p) { return {p.x, p.y, p.z}; }

}  // namespace handsight::sim
