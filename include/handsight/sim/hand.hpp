#pragma once
// Articulated hand model of the simulator: a wrist, a palm and five fingers with three
// phalanges each, posed by joint angles (degrees) within anatomical limits, for a "subject"
// with its own hand size and proportions, left or right.
//
// Keypoints: the usual 21 (MediaPipe / OpenPose order):
//   0 wrist; thumb 1 CMC, 2 MCP, 3 IP, 4 tip; index 5 MCP, 6 PIP, 7 DIP, 8 tip;
//   middle 9-12; ring 13-16; little 17-20.
//
// Hand frame (right hand; millimetres): origin at the palm centre (midway between the wrist
// and the middle-finger MCP), x towards the thumb side, y from the knuckles towards the wrist
// (fingers point to -y), z out of the back of the hand (the palm faces -z). With the identity
// HandTransform the hand is upright in front of the camera (camera frame: x right, y down,
// z forward) with its palm facing the camera and, for a right hand, the thumb at image right.
// A left hand is the mirror image (x negated in the hand frame).
// Flexion bends a finger towards the palm (-z); positive abduction of a finger moves it
// towards the thumb side.
#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "handsight/geometry/rotation.hpp"

namespace handsight::sim {

inline constexpr int kHandKeypoints = 21;
inline constexpr std::array<int, 5> kFingertipKeypoints{4, 8, 12, 16, 20};
enum class Finger { Thumb = 0, Index = 1, Middle = 2, Ring = 3, Little = 4 };
/// "wrist", "thumb_cmc", ..., "little_tip" in keypoint order.
const std::array<std::string, kHandKeypoints>& hand_keypoint_names();
/// "thumb", "index", "middle", "ring", "little".
const std::array<std::string, 5>& finger_names();

enum class HandSide { Right, Left };
const char* to_string(HandSide s);  ///< "right" / "left"

/// Joint angles of one finger, degrees.
/// Fingers: abduction at the MCP, flex = {MCP, PIP, DIP}.
/// Thumb: abduction = CMC abduction (in the palm plane, away from the index), flex = {CMC
/// flexion (opposition, across the palm), MCP, IP}.
struct FingerAngles {
  double abduction = 0;
  std::array<double, 3> flex{0, 0, 0};
  bool operator==(const FingerAngles&) const = default;
};

/// A hand pose: five fingers' joint angles (thumb first) and the wrist's flexion/deviation.
struct HandPose {
  std::string name;  ///< preset name or "" for a free pose
  std::array<FingerAngles, 5> fingers{};
  double wrist_flexion = 0;    ///< bends the palm about the wrist (positive = towards the palm)
  double wrist_deviation = 0;  ///< in the palm plane (positive = towards the thumb)
};

/// Anatomical range of one joint angle, degrees.
struct AngleRange {
  double min, max;
};
struct JointLimits {
  AngleRange finger_abduction{-20, 20}, mcp{-10, 90}, pip{0, 110}, dip{0, 80};
  AngleRange thumb_abduction{-15, 50}, thumb_cmc{-10, 70}, thumb_mcp{-5, 70}, thumb_ip{-10, 85};
  AngleRange wrist_flexion{-60, 60}, wrist_deviation{-20, 30};
};
const JointLimits& hand_joint_limits();
/// Every angle clamped into hand_joint_limits() (no backward bending of PIP/DIP).
HandPose clamp_to_limits(const HandPose& p);

/// Linear interpolation of every joint angle: t = 0 gives `a`, t = 1 gives `b` (t clamped
/// into [0, 1]); name is a's for t < 0.5, else b's.
HandPose interpolate(const HandPose& a, const HandPose& b, double t);

/// Every preset name (open_palm, fist, point, victory, two, three, four, ok, thumbs_up, pinch,
/// call, rock, ily, gun, claw, flat, sl_0 .. sl_9, ...), in a fixed order.
const std::vector<std::string>& hand_pose_names();
/// A named preset; throws InputError for an unknown name (listing the known ones).
const HandPose& hand_pose(const std::string& name);

/// A person's hand: size, proportions and side. Millimetres.
struct HandSubject {
  int id = 0;
  HandSide side = HandSide::Right;
  double palm_length = 92;  ///< wrist keypoint -> middle MCP
  double palm_width = 84;   ///< across the knuckles, outer surfaces
  /// phalanx lengths per finger: thumb {metacarpal, proximal, distal}, others
  /// {proximal, middle, distal} (joint centre to joint centre; the distal one ends at the tip)
  std::array<std::array<double, 3>, 5> phalanx{{{44, 32, 27}, {40, 24, 21}, {45, 28, 23}, {42, 27, 22}, {33, 20, 19}}};
  /// capsule radius per finger (proximal phalanx; the middle/distal ones taper by 8%/15%)
  std::array<double, 5> finger_radius{10.5, 9.0, 9.2, 8.8, 7.8};
  double forearm_radius = 27;
  double hand_length() const { return palm_length + phalanx[2][0] + phalanx[2][1] + phalanx[2][2]; }

  /// The reference adult hand (id 0).
  static HandSubject standard(HandSide side = HandSide::Right);
  /// Subject `id`: hand length 160-205 mm and per-finger proportions varied
  /// deterministically from the id (id 0 = standard()).
  static HandSubject make(int id, HandSide side);
};

/// Rigid placement of the hand frame (origin = palm centre) in the camera frame:
/// X_cam = R * X_hand + t.
struct HandTransform {
  cv::Matx33d R = cv::Matx33d::eye();
  cv::Vec3d t{0, 0, 500};
  cv::Point3d apply(const cv::Point3d& p) const;
};
/// Rotation from Euler angles in degrees, applied about the camera axes in the order x, y, z:
/// R = Rz(rz) * Ry(ry) * Rx(rx) (geometry/rotation.hpp: the glove reports in the same).
using handsight::rotation_xyz_deg;

/// One capsule (a phalanx, a metacarpal, the forearm) of a posed hand, camera frame.
struct HandCapsule {
  cv::Point3d a, b;
  double radius;
  int part;  ///< HandPart
};
/// Part ids used in render labels (label = label_base + part).
enum HandPart : int {
  kPartPalm = 0,
  kPartForearm = 1,
  kPartPhalanxBase = 2,  ///< finger f, phalanx s (0 = proximal/metacarpal for the thumb): 2 + 3f + s
  kPartCount = 17
};
inline int phalanx_part(int finger, int segment) { return kPartPhalanxBase + 3 * finger + segment; }

/// A hand posed in the camera frame: keypoints, the shapes to render, and the frames needed
/// to place surface patches.
struct PosedHand {
  HandSide side = HandSide::Right;
  std::array<cv::Point3d, kHandKeypoints> keypoints;  ///< camera frame, mm
  cv::Point3d palm_center;                            ///< origin of the hand frame
  cv::Vec3d palm_normal;                              ///< unit, out of the palm side (the palm faces this way)
  cv::Vec3d finger_axis;                              ///< unit, palm centre -> middle MCP direction
  std::vector<HandCapsule> capsules;
};

class HandModel {
 public:
  explicit HandModel(HandSubject subject = HandSubject::standard()) : subject_(std::move(subject)) {}
  const HandSubject& subject() const { return subject_; }
  /// The 21 keypoints (camera frame, mm) of `pose` (clamped to the joint limits first).
  std::array<cv::Point3d, kHandKeypoints> keypoints3d(const HandPose& pose, const HandTransform& where) const;
  /// Keypoints plus the capsules to render; `with_forearm` adds the forearm capsule.
  PosedHand pose(const HandPose& pose, const HandTransform& where, bool with_forearm = true) const;

 private:
  HandSubject subject_;
};

}  // namespace handsight::sim
