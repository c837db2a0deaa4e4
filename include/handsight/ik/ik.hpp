#pragma once
// Analytic inverse kinematics (seed 001 §4.4, after the Boulic et al. work it reviews in
// §2.3): the shortest-arc rotation between two directions (Melax, Game Programming Gems 1
// §2.10), look-at IK clamped to a view cone (§4.4.1: the head turns toward a target inside
// a 120° cone), and two-bone IK by the law of cosines (§4.4.2) with an elbow swivel angle
// and joint limits. Every function is total: degenerate inputs (zero vectors, targets out of
// reach or at the root) give a finite, well-defined answer, never NaN.
//
// Conventions: rotations are 3x3 matrices acting on column vectors (v' = R v); angles in
// degrees at the API, lengths in any unit (the app uses mm).
#include <opencv2/core.hpp>

namespace handsight::ik {

/// The rotation of least angle taking direction `from` onto direction `to` (both need not be
/// unit). Antiparallel directions turn 180° about an axis perpendicular to `from`; a zero
/// vector gives the identity.
cv::Matx33d shortest_arc(const cv::Vec3d& from, const cv::Vec3d& to);

/// Rotation of `angle_deg` about `axis` (Rodrigues; a zero axis gives the identity).
cv::Matx33d axis_angle(const cv::Vec3d& axis, double angle_deg);

/// Angle between two directions, degrees in [0, 180] (0 when either is zero).
double angle_deg(const cv::Vec3d& a, const cv::Vec3d& b);

struct LookAt {
  cv::Matx33d rotation = cv::Matx33d::eye();  ///< applied to `forward` it gives `direction`
  cv::Vec3d direction{0, 0, 1};               ///< where the bone points now (unit)
  double angle_deg = 0;                       ///< rotation applied (<= cone_deg / 2)
  bool clamped = false;                       ///< the target was outside the cone
};

/// Look-at IK (§4.4.1): turns a bone whose forward vector is `forward` toward `to_target` by
/// the shortest arc, the angle capped to half the cone's opening `cone_deg` (120° in the seed:
/// at most 60° away from the rest direction).
LookAt look_at(const cv::Vec3d& forward, const cv::Vec3d& to_target, double cone_deg = 120);

struct TwoBoneLimits {
  double elbow_min_deg = 25;    ///< smallest inner elbow angle (fully flexed, §2.3's singular posture)
  double elbow_max_deg = 180;   ///< largest inner angle (180 = straight, never hyperextended)
  double swivel_min_deg = -60;  ///< elbow swivel about the shoulder-target axis, from the pole direction
  double swivel_max_deg = 90;
};

struct TwoBone {
  cv::Vec3d mid{0, 0, 0};  ///< elbow position
  cv::Vec3d end{0, 0, 0};  ///< where the end effector (wrist) lands
  double elbow_deg = 180;  ///< inner angle at the elbow (law of cosines, clamped to the limits)
  double swivel_deg = 0;   ///< applied swivel (clamped to the limits)
  double error = 0;        ///< |end - target|
  bool reached = true;     ///< error within 1e-6 of the lengths
  bool stretched = false;  ///< the target was beyond reach: the arm points at it, straight
};

/// Two-bone IK (§4.4.2): root (shoulder) at `root`, bones of lengths `a` (upper arm) and `b`
/// (forearm), target `target`. The inner elbow angle is x = acos((a² + b² - c²) / 2ab) with
/// c = |target - root| (clamped to the limits); the elbow lies in the plane of the root-target
/// axis and `pole` (the natural bend direction, e.g. down and back for an arm), turned about
/// that axis by `swivel_deg` (clamped). A target farther than a + b stretches the arm straight
/// toward it; a target at the root keeps the pole's bend.
TwoBone two_bone(const cv::Vec3d& root, double a, double b, const cv::Vec3d& target, const cv::Vec3d& pole,
                 double swivel_deg = 0, const TwoBoneLimits& limits = {});

/// Euler angles (degrees) of R = Rz(z) * Rx(x) * Ry(y): the BVH channel order
/// "Zrotation Xrotation Yrotation". Returns {z, x, y}.
cv::Vec3d euler_zxy_deg(const cv::Matx33d& R);
/// Rz(z) * Rx(x) * Ry(y) from degrees (the inverse of euler_zxy_deg).
cv::Matx33d from_euler_zxy_deg(double z, double x, double y);

}  // namespace handsight::ik
