// The upper-body skeleton, its calibration pose and the BVH recording (see skeleton.hpp).
#include "handsight/ik/skeleton.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iterator>

#include <fmt/format.h>

#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"

namespace handsight::ik {

namespace {

// Segment lengths as fractions of the body height (Drillis & Contini via Winter, Table 4.1;
// the trunk split at the lumbar joint, the head's face centre from the skull base).
constexpr double rLowerBack = 0.10, rSpine = 0.20, rNeck = 0.04, rHeadUp = 0.06, rHeadForward = 0.055, rHeadTop = 0.13,
                 rClavicle = 0.1225, rUpperArm = 0.186, rForearm = 0.146, rPalm = 0.054, rHipsHeight = 0.53;

constexpr const char* kNames[kJointCount] = {"Hips",          "Spine",    "Neck",         "Head",
                                             "LeftShoulder",  "LeftArm",  "LeftForeArm",  "LeftHand",
                                             "RightShoulder", "RightArm", "RightForeArm", "RightHand"};
constexpr int kParents[kJointCount] = {-1,       kHips,        kSpine, kNeck,          kSpine,    kLeftShoulder,
                                       kLeftArm, kLeftForeArm, kSpine, kRightShoulder, kRightArm, kRightForeArm};

/// Camera frame (x right, y down, z forward) <-> skeleton axes (Y up, facing the camera): a
/// half turn about x, its own inverse.
cv::Vec3d flip(const cv::Point3d& p) { return {p.x, -p.y, -p.z}; }
cv::Point3d unflip(const cv::Vec3d& v) { return {v[0], -v[1], -v[2]}; }

cv::Vec3d unit(const cv::Vec3d& v, const cv::Vec3d& fallback) {
  const double n = cv::norm(v);
  return n > 1e-12 ? v / n : fallback;
}

}  // namespace

const char* joint_name(int j) { return j >= 0 && j < kJointCount ? kNames[j] : "?"; }
int joint_parent(int j) { return j >= 0 && j < kJointCount ? kParents[j] : -1; }

BodyLengths BodyLengths::from_height(double h) {
  return {.lower_back = rLowerBack * h,
          .spine = rSpine * h,
          .neck = rNeck * h,
          .head_up = rHeadUp * h,
          .head_forward = rHeadForward * h,
          .head_top = rHeadTop * h,
          .clavicle = rClavicle * h,
          .upper_arm = rUpperArm * h,
          .forearm = rForearm * h,
          .palm = rPalm * h,
          .hips_height = rHipsHeight * h};
}

BodyLengths calibrate_lengths(const cv::Point3d& face, const cv::Point3d& left, const cv::Point3d& right) {
  const cv::Point3d hands = (left + right) * 0.5;
  // Arms straight forward: the palms are an arm's length in front of the shoulders, which are
  // head_forward behind the face; so face-to-palm depth = (arm - head_forward) = 0.331 H.
  const double depth = face.z - hands.z;
  const double spread = cv::norm(left - right);
  const double drop = hands.y - face.y;  // camera y points down
  const double level = std::abs(left.y - right.y);
  auto bad = [](const std::string& why) {
    return InputError("mocap calibration pose: " + why +
                      " (stand facing the cameras with both arms straight forward at shoulder height)");
  };
  if (depth < 250 || depth > 1000)
    throw bad(fmt::format("the hands are {:.0f} mm in front of the face, expected 250-1000", depth));
  if (spread < 150 || spread > 800) throw bad(fmt::format("the hands are {:.0f} mm apart, expected 150-800", spread));
  if (drop < 40 || drop > 400)
    throw bad(fmt::format("the hands are {:.0f} mm below the face, expected 40-400 (shoulder height)", drop));
  if (level > 150) throw bad(fmt::format("one hand is {:.0f} mm higher than the other", level));
  const double h_arm = depth / (rUpperArm + rForearm + rPalm - rHeadForward);
  const double h_spread = spread / (2 * rClavicle);
  const double h_drop = drop / (rNeck + rHeadUp);
  double hs[3] = {h_arm, h_spread, h_drop};
  std::sort(hs, hs + 3);
  const double h = hs[1];  // the median: one odd measure does not scale the whole body
  BodyLengths L = BodyLengths::from_height(h);
  L.upper_arm = rUpperArm * h_arm, L.forearm = rForearm * h_arm, L.palm = rPalm * h_arm;
  L.head_forward = rHeadForward * h_arm;
  L.clavicle = spread / 2;
  L.neck = drop * rNeck / (rNeck + rHeadUp), L.head_up = drop * rHeadUp / (rNeck + rHeadUp);
  return L;
}

Skeleton::Skeleton(BodyLengths lengths, SkeletonOptions opt) : len_(lengths), opt_(opt) {
  const double values[] = {len_.lower_back, len_.spine,     len_.neck,    len_.head_up, len_.head_top,
                           len_.clavicle,   len_.upper_arm, len_.forearm, len_.palm,    len_.hips_height};
  for (double v : values)
    if (!(v > 0 && v < 5000)) throw InputError(fmt::format("mocap skeleton: a segment length of {} mm", v));
}

void Skeleton::reset() {
  prev_x_ = {1, 0, 0};
  origin_.reset();
}

cv::Vec3d Skeleton::offset(int j) const {
  switch (j) {
    case kHips: return {0, 0, 0};
    case kSpine: return {0, len_.lower_back, 0};
    case kNeck:
    case kLeftShoulder:
    case kRightShoulder: return {0, len_.spine, 0};
    case kHead: return {0, len_.neck, 0};
    case kLeftArm: return {len_.clavicle, 0, 0};
    case kRightArm: return {-len_.clavicle, 0, 0};
    case kLeftForeArm: return {len_.upper_arm, 0, 0};
    case kRightForeArm: return {-len_.upper_arm, 0, 0};
    case kLeftHand: return {len_.forearm, 0, 0};
    case kRightHand: return {-len_.forearm, 0, 0};
    default: return {0, 0, 0};
  }
}

cv::Vec3d Skeleton::end_site(int j) const {
  if (j == kHead) return {0, len_.head_top, 0};
  if (j == kLeftHand) return {2 * len_.palm, 0, 0};
  if (j == kRightHand) return {-2 * len_.palm, 0, 0};
  return {0, 0, 0};
}

void Skeleton::solve(const cv::Point3d& face_cam, const cv::Point3d& left_cam, const cv::Point3d& right_cam,
                     SkeletonPose& out) {
  const cv::Vec3d F = flip(face_cam);
  const std::array<cv::Vec3d, 2> hand{flip(left_cam), flip(right_cam)};
  // 1. Root yaw (SIK's X axis): right wrist -> left wrist in the horizontal plane, blended with
  //    the previous frame's axis, limited so crossing hands cannot spin the body round.
  cv::Vec3d xm = hand[0] - hand[1];
  xm[1] = 0;
  const cv::Vec3d x = unit(opt_.yaw_weight * unit(xm, prev_x_) + (1 - opt_.yaw_weight) * prev_x_, prev_x_);
  const double yaw = std::clamp(std::atan2(-x[2], x[0]) * 180 / CV_PI, -opt_.max_yaw_deg, opt_.max_yaw_deg);
  const cv::Matx33d B = axis_angle({0, 1, 0}, yaw);
  prev_x_ = B * cv::Vec3d(1, 0, 0);
  auto& G = out.global;
  auto& P = out.position;
  std::array<cv::Vec3d, kJointCount> p;
  // 2. Head: look-at toward the cameras (the player faces the screen the rig sits on, §4.6)
  //    inside the cone; the root then hangs below the head so the face lands on its target.
  const cv::Vec3d face_local(0, len_.head_up, len_.head_forward);
  const cv::Vec3d head_guess = F - B * face_local;
  const LookAt look = look_at(B * cv::Vec3d(0, 0, 1), -head_guess, opt_.head_cone_deg);
  G[kHips] = G[kSpine] = G[kNeck] = B;
  G[kHead] = look.rotation * B;
  p[kHead] = F - G[kHead] * face_local;
  p[kNeck] = p[kHead] - B * offset(kHead);
  p[kSpine] = p[kNeck] - B * offset(kNeck);
  p[kHips] = p[kSpine] - B * offset(kSpine);
  out.head_end = unflip(p[kHead] + G[kHead] * face_local);
  out.head_error_mm = cv::norm(out.head_end - face_cam);
  out.head_clamped = look.clamped;
  // 3. Clavicles, then each arm by two-bone IK to its palm centre.
  for (int s = 0; s < 2; ++s) {
    const double side = s == 0 ? 1 : -1;
    const int clav = s == 0 ? kLeftShoulder : kRightShoulder;
    const cv::Vec3d T = hand[s];
    const cv::Vec3d N = p[kNeck];
    p[clav] = N;
    const cv::Vec3d rest = B * cv::Vec3d(side, 0, 0);
    const LookAt cl = look_at(rest, T - N, opt_.clavicle_cone_deg);
    G[clav] = axis_angle(rest.cross(cl.direction), cl.angle_deg * opt_.clavicle_share) * B;
    const cv::Vec3d S = N + G[clav] * offset(clav + 1);
    p[clav + 1] = S;
    // Natural elbow: bent down, back and a little out; it swings out as the hand rises.
    const cv::Vec3d pole = B * cv::Vec3d(0.3 * side, -1, -0.4);
    const cv::Vec3d axis = unit(T - S, rest);
    const double rise = std::clamp(1 + (T[1] - S[1]) / len_.arm(), 0.0, 1.0);
    const double swivel = side * ((B.t() * axis)[2] >= 0 ? 1 : -1) * opt_.elbow_swivel_deg * rise;
    const TwoBone tb = two_bone(S, len_.upper_arm, len_.forearm + len_.palm, T, pole, swivel, opt_.arm_limits);
    const cv::Vec3d E = tb.mid;
    const cv::Vec3d W = E + len_.forearm * unit(tb.end - E, axis);
    p[clav + 2] = E;
    p[clav + 3] = W;
    G[clav + 1] = shortest_arc(G[clav] * cv::Vec3d(side, 0, 0), E - S) * G[clav];
    G[clav + 2] = shortest_arc(G[clav + 1] * cv::Vec3d(side, 0, 0), W - E) * G[clav + 1];
    G[clav + 3] = G[clav + 2];
    out.hand_end[s] = unflip(tb.end);
    out.hand_error_mm[s] = cv::norm(tb.end - T);
    out.stretched[s] = tb.stretched;
  }
  for (int j = 0; j < kJointCount; ++j) {
    const int parent = joint_parent(j);
    out.local[j] = parent < 0 ? G[j] : G[parent].t() * G[j];
    P[j] = unflip(p[j]);
  }
  if (!origin_) origin_ = cv::Vec3d(p[kHips][0], p[kHips][1] - len_.hips_height, p[kHips][2]);
  const cv::Vec3d r = p[kHips] - *origin_;
  out.root_skeleton = {r[0], r[1], r[2]};
}

// ----------------------------------------------------------------------------- BVH

void BvhRecorder::set_frame_time(double s) {
  if (!(s > 0 && s < 1e6)) throw InputError(fmt::format("BVH recording: frame time {} s must be positive", s));
  frame_time_ = s;
}

BvhRecorder::BvhRecorder(const Skeleton& sk, double frame_time_s) {
  set_frame_time(frame_time_s);
  set_skeleton(sk);
  motion_.reserve(1 << 16);
}

void BvhRecorder::set_skeleton(const Skeleton& sk) {
  constexpr double cm = 0.1;
  rest_hips_cm_ = sk.lengths().hips_height * cm;
  std::string& h = hierarchy_;
  auto vec = [](const cv::Vec3d& v) { return fmt::format("{:.4f} {:.4f} {:.4f}", v[0] * cm, v[1] * cm, v[2] * cm); };
  // Depth-first over the joint list (its order is the BVH's channel order).
  std::function<void(int, int)> emit = [&](int j, int depth) {
    const std::string ind(static_cast<size_t>(depth) * 2, ' ');
    h += ind + (j == kHips ? "ROOT " : "JOINT ") + joint_name(j) + "\n" + ind + "{\n";
    h += ind + "  OFFSET " + vec(sk.offset(j)) + "\n";
    h += ind + (j == kHips ? "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                           : "  CHANNELS 3 Zrotation Xrotation Yrotation\n");
    bool child = false;
    for (int c = 0; c < kJointCount; ++c)
      if (joint_parent(c) == j) emit(c, depth + 1), child = true;
    if (!child)
      h += ind + "  End Site\n" + ind + "  {\n" + ind + "    OFFSET " + vec(sk.end_site(j)) + "\n" + ind + "  }\n";
    h += ind + "}\n";
  };
  h = "HIERARCHY\n";
  emit(kHips, 0);
}

void BvhRecorder::hold() {
  if (last_.empty()) {
    last_ = fmt::format("{:.3f} {:.3f} {:.3f}", 0.0, rest_hips_cm_, 0.0);
    for (int j = 0; j < kJointCount; ++j) last_ += " 0.0000 0.0000 0.0000";
    last_ += '\n';
  }
  motion_ += last_;
  ++frames_;
}

void BvhRecorder::add(const SkeletonPose& pose) {
  const cv::Point3d& r = pose.root_skeleton;
  last_.clear();
  fmt::format_to(std::back_inserter(last_), "{:.3f} {:.3f} {:.3f}", r.x * 0.1, r.y * 0.1, r.z * 0.1);
  for (int j = 0; j < kJointCount; ++j) {
    const cv::Vec3d e = euler_zxy_deg(pose.local[j]);
    fmt::format_to(std::back_inserter(last_), " {:.4f} {:.4f} {:.4f}", e[0], e[1], e[2]);
  }
  last_ += '\n';
  motion_ += last_;
  ++frames_;
}

std::string BvhRecorder::text() const {
  return hierarchy_ + fmt::format("MOTION\nFrames: {}\nFrame Time: {:.6f}\n", frames_, frame_time_) + motion_;
}

void BvhRecorder::save(const std::string& path) const { write_file_atomic(path, text()); }

}  // namespace handsight::ik
