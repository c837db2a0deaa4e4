#pragma once
// An upper-body skeleton driven by three end effectors (head, left hand, right hand), solved
// the way seed 001 §4.4 and the Sequential IK of Boulic et al. (§2.3, Equation 2.2) do it:
// the root's orientation from the wrists (SIK's X direction: right wrist -> left wrist in the
// horizontal plane, blended with the previous frame's), the head by look-at IK inside a 120°
// cone, the clavicles turned part of the way toward their hands, each arm by two-bone IK.
// Rest lengths come from a short calibration pose (arms straight forward at shoulder height)
// or, without one, from a body height and anthropometric ratios (Drillis & Contini, as in
// Winter's "Biomechanics and Motor Control of Human Movement", Table 4.1).
//
// Frames: the solver takes and returns positions in the camera (left rig camera) frame, mm:
// x right, y down, z forward. The skeleton's own frame (the BVH frame) is Y up, the character
// facing +Z (toward the cameras), X = the character's left: x_b = x_c, y_b = -y_c, z_b = -z_c,
// with its origin on the floor below the hips of the first solved frame.
//
// Joints (BVH order): Hips (root), Spine, Neck, Head, LeftShoulder (clavicle), LeftArm,
// LeftForeArm, LeftHand, RightShoulder, RightArm, RightForeArm, RightHand.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "handsight/ik/ik.hpp"

namespace handsight::ik {

enum Joint : int {
  kHips,
  kSpine,
  kNeck,
  kHead,
  kLeftShoulder,
  kLeftArm,
  kLeftForeArm,
  kLeftHand,
  kRightShoulder,
  kRightArm,
  kRightForeArm,
  kRightHand,
  kJointCount
};
const char* joint_name(int j);
int joint_parent(int j);  ///< -1 for the root

/// Segment lengths, mm.
struct BodyLengths {
  double lower_back = 0;    ///< hips -> spine joint
  double spine = 0;         ///< spine joint -> neck base
  double neck = 0;          ///< neck base -> head joint (skull base)
  double head_up = 0;       ///< head joint -> face centre, up
  double head_forward = 0;  ///< head joint -> face centre, forward (the face's skin region)
  double head_top = 0;      ///< head joint -> top of the head (the BVH end site)
  double clavicle = 0;      ///< neck base -> shoulder joint, sideways
  double upper_arm = 0;     ///< shoulder -> elbow
  double forearm = 0;       ///< elbow -> wrist
  double palm = 0;          ///< wrist -> palm centre (the hand's skin region)
  double hips_height = 0;   ///< floor -> hips joint
  /// Anthropometric lengths of a person `height_mm` tall.
  static BodyLengths from_height(double height_mm);
  double arm() const { return upper_arm + forearm + palm; }
};

/// Rest lengths from a calibration pose: the person stands facing the cameras with both arms
/// straight forward at shoulder height. Inputs are camera-frame positions (mm) of the face
/// centre and the two palm centres (medians over the pose's frames). The arm length is the
/// hands' depth in front of the shoulders, the clavicles half the hands' spread, the neck the
/// drop from the face to the hands; the rest scale with the height those imply. Throws
/// InputError when the positions do not look like that pose (naming what is off).
BodyLengths calibrate_lengths(const cv::Point3d& face, const cv::Point3d& left_hand, const cv::Point3d& right_hand);

struct SkeletonOptions {
  double head_cone_deg = 120;     ///< §4.4.1's view cone
  double clavicle_share = 0.3;    ///< fraction of the shortest arc toward the hand the clavicle takes
  double clavicle_cone_deg = 40;  ///< the clavicle turns at most half this
  double yaw_weight = 0.3;        ///< SIK's w1 (wrists); the previous frame's X axis gets 1 - w1
  double max_yaw_deg = 60;        ///< the root turns at most this far from facing the cameras
  double elbow_swivel_deg = 30;   ///< elbows swing out by this much as the hands rise to shoulder height
  TwoBoneLimits arm_limits;
};

/// One solved frame.
struct SkeletonPose {
  std::array<cv::Point3d, kJointCount> position{};  ///< joint positions, camera frame, mm
  std::array<cv::Matx33d, kJointCount> local{};     ///< rotation relative to the parent (skeleton frame)
  std::array<cv::Matx33d, kJointCount> global{};    ///< rotation in the skeleton frame
  cv::Point3d root_skeleton{0, 0, 0};               ///< hips in the skeleton frame, mm
  cv::Point3d head_end{0, 0, 0};                    ///< where the face centre lands, camera frame
  std::array<cv::Point3d, 2> hand_end{};            ///< where the palm centres land (0 = left, 1 = right)
  std::array<double, 2> hand_error_mm{0, 0};        ///< |hand_end - target|
  double head_error_mm = 0;
  std::array<bool, 2> stretched{false, false};
  bool head_clamped = false;
};

class Skeleton {
 public:
  explicit Skeleton(BodyLengths lengths, SkeletonOptions opt = {});
  const BodyLengths& lengths() const { return len_; }
  /// Rest offset of joint j from its parent in the skeleton frame (T-pose), mm; the end sites
  /// of Head, LeftHand and RightHand by end_site().
  cv::Vec3d offset(int j) const;
  cv::Vec3d end_site(int j) const;
  /// Solves one frame for the face centre and the palm centres (camera frame, mm).
  void solve(const cv::Point3d& face, const cv::Point3d& left_hand, const cv::Point3d& right_hand, SkeletonPose& out);
  /// Forgets the previous frame (the root's yaw history and the floor origin).
  void reset();

 private:
  BodyLengths len_;
  SkeletonOptions opt_;
  cv::Vec3d prev_x_{1, 0, 0};
  std::optional<cv::Vec3d> origin_;  ///< skeleton-frame origin in the converted camera frame
};

/// A BVH recording (Biovision Hierarchy: HIERARCHY with the joints above, MOTION with one
/// line per frame: root position and every joint's Z X Y rotation in degrees). Lengths are
/// written in centimetres, the unit most importers assume. Frames are kept in memory and the
/// file is written atomically by save() (a failed run leaves nothing behind).
class BvhRecorder {
 public:
  BvhRecorder(const Skeleton& skeleton, double frame_time_s);
  void add(const SkeletonPose& pose);
  /// A frame that holds the last added pose, or the skeleton's rest pose (T-pose, hips at
  /// their height above the origin) before the first: an untracked frame keeps its place.
  void hold();
  /// Rebuilds the HIERARCHY from `skeleton` (the rest lengths found after the first frames).
  void set_skeleton(const Skeleton& skeleton);
  int64_t frames() const { return frames_; }
  /// The MOTION section's "Frame Time" (s); throws InputError unless positive.
  void set_frame_time(double s);
  /// The whole document.
  std::string text() const;
  /// Writes text() to `path` atomically. Throws Error naming the path.
  void save(const std::string& path) const;

 private:
  std::string hierarchy_;
  std::string motion_;
  std::string last_;  ///< the last frame's line
  double rest_hips_cm_ = 0;
  double frame_time_ = 1.0 / 30;
  int64_t frames_ = 0;
};

}  // namespace handsight::ik
