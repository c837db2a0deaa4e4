// Articulated hand: forward kinematics, joint limits, subjects and named presets.
#include "handsight/sim/hand.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "handsight/core/error.hpp"
#include "random.hpp"

namespace handsight::sim {

namespace {
constexpr double kDeg = CV_PI / 180.0;

cv::Matx33d rot_x(double deg) {
  const double c = std::cos(deg * kDeg), s = std::sin(deg * kDeg);
  return {1, 0, 0, 0, c, -s, 0, s, c};
}
cv::Matx33d rot_y(double deg) {
  const double c = std::cos(deg * kDeg), s = std::sin(deg * kDeg);
  return {c, 0, s, 0, 1, 0, -s, 0, c};
}
cv::Matx33d rot_z(double deg) {
  const double c = std::cos(deg * kDeg), s = std::sin(deg * kDeg);
  return {c, -s, 0, s, c, 0, 0, 0, 1};
}
cv::Vec3d down(double len) { return {0, -len, 0}; }  // along a finger's long axis (fingers point to -y)

double clampd(double v, AngleRange r) { return std::clamp(v, r.min, r.max); }

// Finger layout in the hand frame of a right hand (fractions of palm length L / MCP span S).
// Middle MCP on the axis at y = -L/2 (so the palm centre is midway to the wrist).
constexpr std::array<double, 5> kMcpX{0, 0.36, 0.0, -0.31, -0.60};      // x / S (thumb unused)
constexpr std::array<double, 5> kMcpY{0, -0.475, -0.5, -0.47, -0.405};  // y / L
constexpr std::array<double, 5> kSplay{0, 4, 0, -5, -11};               // resting splay, deg
// Thumb: CMC position, resting direction (splay in the palm plane, palmar tilt, axial twist).
constexpr double kThumbCmcX = 0.34, kThumbCmcY = 0.30, kThumbCmcZ = -5;
constexpr double kThumbSplay = 38, kThumbTilt = 22, kThumbTwist = 55;

// Deterministic uniform in [-1, 1) from (id, slot).
double unit_hash(int id, int slot) { return rnd::hash_signed(static_cast<uint64_t>(id), slot, 17); }
}  // namespace

const std::array<std::string, kHandKeypoints>& hand_keypoint_names() {
  static const std::array<std::string, kHandKeypoints> n{
      "wrist",     "thumb_cmc", "thumb_mcp",  "thumb_ip",   "thumb_tip",  "index_mcp",  "index_pip",
      "index_dip", "index_tip", "middle_mcp", "middle_pip", "middle_dip", "middle_tip", "ring_mcp",
      "ring_pip",  "ring_dip",  "ring_tip",   "little_mcp", "little_pip", "little_dip", "little_tip"};
  return n;
}

const std::array<std::string, 5>& finger_names() {
  static const std::array<std::string, 5> n{"thumb", "index", "middle", "ring", "little"};
  return n;
}

const char* to_string(HandSide s) { return s == HandSide::Right ? "right" : "left"; }

const JointLimits& hand_joint_limits() {
  static const JointLimits l;
  return l;
}

HandPose clamp_to_limits(const HandPose& p) {
  const JointLimits& l = hand_joint_limits();
  HandPose q = p;
  auto& t = q.fingers[0];
  t.abduction = clampd(t.abduction, l.thumb_abduction);
  t.flex[0] = clampd(t.flex[0], l.thumb_cmc);
  t.flex[1] = clampd(t.flex[1], l.thumb_mcp);
  t.flex[2] = clampd(t.flex[2], l.thumb_ip);
  for (int f = 1; f < 5; ++f) {
    auto& a = q.fingers[f];
    a.abduction = clampd(a.abduction, l.finger_abduction);
    a.flex[0] = clampd(a.flex[0], l.mcp);
    a.flex[1] = clampd(a.flex[1], l.pip);
    a.flex[2] = clampd(a.flex[2], l.dip);
  }
  q.wrist_flexion = clampd(q.wrist_flexion, l.wrist_flexion);
  q.wrist_deviation = clampd(q.wrist_deviation, l.wrist_deviation);
  return q;
}

HandPose interpolate(const HandPose& a, const HandPose& b, double t) {
  t = std::clamp(t, 0.0, 1.0);
  auto lerp = [t](double x, double y) { return x + (y - x) * t; };
  HandPose r;
  r.name = t < 0.5 ? a.name : b.name;
  for (int f = 0; f < 5; ++f) {
    r.fingers[f].abduction = lerp(a.fingers[f].abduction, b.fingers[f].abduction);
    for (int j = 0; j < 3; ++j) r.fingers[f].flex[j] = lerp(a.fingers[f].flex[j], b.fingers[f].flex[j]);
  }
  r.wrist_flexion = lerp(a.wrist_flexion, b.wrist_flexion);
  r.wrist_deviation = lerp(a.wrist_deviation, b.wrist_deviation);
  if (t == 0.0) return a;
  if (t == 1.0) return b;
  return r;
}

HandSubject HandSubject::standard(HandSide side) {
  HandSubject s;
  s.side = side;
  return s;
}

HandSubject HandSubject::make(int id, HandSide side) {
  HandSubject s = standard(side);
  s.id = id;
  if (id == 0) return s;
  // Overall size: hand length 160..205 mm (standard is ~188); proportions +-6% per finger,
  // palm width +-7%, finger thickness +-8%.
  const double target_length = 182.5 + 22.5 * unit_hash(id, 0);
  const double k = target_length / s.hand_length();
  s.palm_length *= k * (1 + 0.03 * unit_hash(id, 1));
  s.palm_width *= k * (1 + 0.07 * unit_hash(id, 2));
  for (int f = 0; f < 5; ++f) {
    const double fk = k * (1 + 0.06 * unit_hash(id, 10 + f));
    for (int j = 0; j < 3; ++j) s.phalanx[f][j] *= fk * (1 + 0.03 * unit_hash(id, 20 + 3 * f + j));
    s.finger_radius[f] *= k * (1 + 0.08 * unit_hash(id, 40));
  }
  s.forearm_radius *= k * (1 + 0.08 * unit_hash(id, 41));
  return s;
}

cv::Point3d HandTransform::apply(const cv::Point3d& p) const {
  const cv::Vec3d v = R * cv::Vec3d(p.x, p.y, p.z) + t;
  return {v[0], v[1], v[2]};
}

PosedHand HandModel::pose(const HandPose& pose_in, const HandTransform& where, bool with_forearm) const {
  const HandPose p = clamp_to_limits(pose_in);
  const HandSubject& s = subject_;
  const double L = s.palm_length, W = s.palm_width;
  const double span = W - s.finger_radius[1] - s.finger_radius[4];  // index..little MCP centres
  const double palm_r = 0.135 * W;                                  // half the palm thickness

  // Right-hand geometry in the hand frame; mirrored below for a left hand.
  std::array<cv::Vec3d, kHandKeypoints> k;
  std::vector<std::pair<std::array<cv::Vec3d, 2>, std::pair<double, int>>> caps;  // (a,b), (radius, part)
  auto add = [&](const cv::Vec3d& a, const cv::Vec3d& b, double r, int part) { caps.push_back({{a, b}, {r, part}}); };

  k[0] = {0, 0.5 * L, 0};
  // Thumb chain from the CMC.
  {
    const auto& a = p.fingers[0];
    k[1] = {kThumbCmcX * W, kThumbCmcY * L, kThumbCmcZ};
    cv::Matx33d F = rot_z(kThumbSplay + a.abduction) * rot_x(kThumbTilt) * rot_y(kThumbTwist) * rot_x(a.flex[0]);
    k[2] = k[1] + F * down(s.phalanx[0][0]);
    F = F * rot_x(a.flex[1]);
    k[3] = k[2] + F * down(s.phalanx[0][1]);
    F = F * rot_x(a.flex[2]);
    k[4] = k[3] + F * down(s.phalanx[0][2]);
  }
  for (int f = 1; f < 5; ++f) {
    const auto& a = p.fingers[f];
    const int b = 1 + 4 * f;
    k[b] = {kMcpX[f] * span, kMcpY[f] * L, 0};
    cv::Matx33d F = rot_z(kSplay[f] + a.abduction) * rot_x(a.flex[0]);
    k[b + 1] = k[b] + F * down(s.phalanx[f][0]);
    F = F * rot_x(a.flex[1]);
    k[b + 2] = k[b + 1] + F * down(s.phalanx[f][1]);
    F = F * rot_x(a.flex[2]);
    k[b + 3] = k[b + 2] + F * down(s.phalanx[f][2]);
  }

  // Shapes. Fingers: three capsules tapering; the distal one stops one radius short of the tip
  // so the rendered finger ends at the tip keypoint.
  for (int f = 0; f < 5; ++f) {
    const int b = f == 0 ? 1 : 1 + 4 * f;
    const double r0 = s.finger_radius[f];
    const std::array<double, 3> r{f == 0 ? r0 * 1.12 : r0, r0 * 0.92, r0 * 0.85};
    for (int j = 0; j < 3; ++j) {
      cv::Vec3d a = k[b + j], e = k[b + j + 1];
      if (j == 2) {
        const cv::Vec3d d = e - a;
        const double n = cv::norm(d);
        if (n > r[2] * 1.01) e = e - d * (r[2] / n);
      }
      add(a, e, r[j], phalanx_part(f, j));
    }
  }
  // Palm: four metacarpals from the carpus to the MCPs, the knuckle bar, the heel of the hand,
  // and the thenar web between the thumb metacarpal and the index metacarpal.
  std::array<cv::Vec3d, 5> carpus;
  for (int f = 1; f < 5; ++f) {
    const cv::Vec3d m = k[1 + 4 * f];
    carpus[f] = {m[0] * 0.55, 0.30 * L, 0};
    add(carpus[f], m, palm_r * (f == 4 ? 0.95 : 1.0), kPartPalm);
  }
  // Cross bars fill the spaces between the metacarpals so the palm is one solid slab.
  for (double f : {0.15, 0.4, 0.65, 0.88}) {
    const cv::Vec3d a = k[5] + (carpus[1] - k[5]) * f, b = k[17] + (carpus[4] - k[17]) * f;
    add(a, b, palm_r * 0.97, kPartPalm);
  }
  add(k[5], k[17], palm_r * 0.9, kPartPalm);
  add(cv::Vec3d{0.22 * W, 0.36 * L, 0}, cv::Vec3d{-0.26 * W, 0.33 * L, 0}, palm_r * 1.15, kPartPalm);
  add(k[1] + 0.35 * (k[2] - k[1]), cv::Vec3d{0.26 * W, -0.1 * L, 0}, palm_r * 0.95, kPartPalm);
  add(cv::Vec3d{0.18 * W, 0.1 * L, 0}, cv::Vec3d{-0.22 * W, 0.05 * L, 0}, palm_r * 1.05, kPartPalm);
  if (with_forearm) {
    const cv::Vec3d dir =
        rot_z(-p.wrist_deviation) * rot_x(-p.wrist_flexion) * cv::Vec3d(0, std::cos(25 * kDeg), std::sin(25 * kDeg));
    const cv::Vec3d start = k[0] + dir * (0.55 * s.forearm_radius);
    add(start, start + dir * 260.0, s.forearm_radius, kPartForearm);
  }

  const double mirror = s.side == HandSide::Left ? -1.0 : 1.0;
  auto to_cam = [&](const cv::Vec3d& v) { return where.apply({mirror * v[0], v[1], v[2]}); };
  PosedHand out;
  out.side = s.side;
  for (int i = 0; i < kHandKeypoints; ++i) out.keypoints[i] = to_cam(k[i]);
  out.palm_center = to_cam({0, 0, 0});
  out.palm_normal = where.R * cv::Vec3d(0, 0, -1);
  out.finger_axis = where.R * cv::Vec3d(0, -1, 0);
  out.capsules.reserve(caps.size());
  for (const auto& c : caps)
    out.capsules.push_back({to_cam(c.first[0]), to_cam(c.first[1]), c.second.first, c.second.second});
  return out;
}

std::array<cv::Point3d, kHandKeypoints> HandModel::keypoints3d(const HandPose& pose, const HandTransform& where) const {
  return this->pose(pose, where, false).keypoints;
}

// ---------------------------------------------------------------------------------------------
// Presets.
namespace {
FingerAngles F(double abd, double mcp, double pip, double dip) { return {abd, {mcp, pip, dip}}; }
const FingerAngles kCurl = F(0, 88, 100, 65);

HandPose make(const std::string& name, FingerAngles thumb, FingerAngles index, FingerAngles middle, FingerAngles ring,
              FingerAngles little) {
  HandPose p;
  p.name = name;
  p.fingers = {thumb, index, middle, ring, little};
  return p;
}

// Solves the thumb's four angles so that its tip touches the tip of `finger` (pad to pad) for the
// standard right hand: coordinate descent within the joint limits, from a plausible start.
HandPose touch_thumb_to(HandPose p, int finger) {
  const HandModel model(HandSubject::standard());
  const HandTransform id{cv::Matx33d::eye(), {0, 0, 0}};
  const HandSubject& s = model.subject();
  const double want = 0.95 * (s.finger_radius[0] * 0.85 + s.finger_radius[finger] * 0.85);
  auto cost = [&](const HandPose& q) {
    const PosedHand h = model.pose(q, id, false);
    const HandCapsule& t = h.capsules[2];               // thumb distal
    const HandCapsule& f = h.capsules[3 * finger + 2];  // finger distal
    const double d = cv::norm(t.b - f.b) - want;
    const auto& a = q.fingers[0];
    return d * d + 0.002 * (a.flex[1] * a.flex[1] + a.flex[2] * a.flex[2]);
  };
  p.fingers[0] = F(0, 30, 20, 15);
  double best = cost(p);
  for (double step = 16; step > 0.1; step *= 0.5) {
    bool improved = true;
    while (improved) {
      improved = false;
      for (int j = 0; j < 4; ++j)
        for (double sgn : {-1.0, 1.0}) {
          HandPose q = p;
          double& v = j == 0 ? q.fingers[0].abduction : q.fingers[0].flex[j - 1];
          v += sgn * step;
          q = clamp_to_limits(q);
          const double c = cost(q);
          if (c < best - 1e-9) {
            best = c;
            p = q;
            improved = true;
          }
        }
    }
  }
  return p;
}

std::vector<HandPose> build_presets() {
  const FingerAngles thumb_out = F(12, 0, 0, 0), thumb_over = F(0, 48, 38, 30), thumb_fold = F(-10, 66, 42, 40);
  std::vector<HandPose> v;
  v.push_back(make("open_palm", thumb_out, F(7, 0, 0, 0), F(1, 0, 0, 0), F(-5, 0, 0, 0), F(-12, 0, 0, 0)));
  v.push_back(make("fist", F(-5, 45, 40, 35), kCurl, kCurl, kCurl, kCurl));
  v.push_back(make("point", thumb_over, F(0, 0, 0, 0), kCurl, kCurl, kCurl));
  v.push_back(make("victory", F(-5, 58, 42, 30), F(9, 0, 0, 0), F(-7, 0, 0, 0), kCurl, kCurl));
  v.push_back(make("two", F(-5, 58, 42, 30), F(-3, 0, 0, 0), F(1, 0, 0, 0), kCurl, kCurl));
  v.push_back(make("three", F(-8, 62, 45, 40), F(6, 0, 0, 0), F(0, 0, 0, 0), F(-6, 0, 0, 0), kCurl));
  v.push_back(make("four", thumb_fold, F(5, 0, 0, 0), F(0, 0, 0, 0), F(-4, 0, 0, 0), F(-9, 0, 0, 0)));
  v.push_back(touch_thumb_to(make("ok", {}, F(0, 42, 48, 30), F(0, 5, 0, 0), F(-6, 8, 0, 0), F(-14, 10, 0, 0)), 1));
  v.push_back(make("thumbs_up", F(12, -5, -5, -5), kCurl, kCurl, kCurl, kCurl));
  v.push_back(
      touch_thumb_to(make("pinch", {}, F(0, 38, 42, 25), F(0, 45, 65, 40), F(0, 55, 75, 45), F(0, 60, 80, 50)), 1));
  v.push_back(make("call", F(32, -5, 0, 0), kCurl, kCurl, kCurl, F(-16, 0, 0, 0)));
  v.push_back(make("rock", thumb_over, F(6, 0, 0, 0), kCurl, kCurl, F(-14, 0, 0, 0)));
  v.push_back(make("ily", thumb_out, F(6, 0, 0, 0), kCurl, kCurl, F(-14, 0, 0, 0)));
  v.push_back(make("gun", F(22, 0, 0, 0), F(0, 0, 0, 0), kCurl, kCurl, kCurl));
  v.push_back(
      make("claw", F(12, 20, 25, 35), F(6, 25, 75, 55), F(0, 25, 75, 55), F(-5, 25, 75, 55), F(-11, 25, 75, 55)));
  v.push_back(make("flat", F(-8, 5, 5, 0), F(-3, 0, 0, 0), F(0, 0, 0, 0), F(4, 0, 0, 0), F(9, 0, 0, 0)));
  v.push_back(make("middle_curl", thumb_out, F(6, 0, 0, 0), kCurl, F(-5, 0, 0, 0), F(-12, 0, 0, 0)));
  v.push_back(make("little_up", thumb_over, kCurl, kCurl, kCurl, F(-8, 0, 0, 0)));
  // Sign-language digits (ASL): 0 = O, 1 index, 2 V, 3 thumb+index+middle, 4 four fingers,
  // 5 all spread, 6..9 thumb touching the little/ring/middle/index tip.
  v.push_back(
      touch_thumb_to(make("sl_0", {}, F(0, 45, 55, 35), F(0, 48, 58, 35), F(0, 50, 60, 35), F(0, 52, 62, 35)), 1));
  v.push_back(make("sl_1", F(-12, 60, 35, 20), F(0, 0, 0, 0), kCurl, kCurl, kCurl));
  v.push_back(make("sl_2", F(-10, 62, 42, 30), F(11, 0, 0, 0), F(-9, 0, 0, 0), kCurl, kCurl));
  v.push_back(make("sl_3", F(20, 0, 0, 0), F(7, 0, 0, 0), F(-5, 0, 0, 0), kCurl, kCurl));
  v.push_back(make("sl_4", F(-12, 70, 50, 45), F(-2, 0, 0, 0), F(0, 0, 0, 0), F(2, 0, 0, 0), F(6, 0, 0, 0)));
  v.push_back(make("sl_5", F(38, -5, -5, 0), F(12, 0, 0, 0), F(2, 0, 0, 0), F(-8, 0, 0, 0), F(-18, 0, 0, 0)));
  v.push_back(touch_thumb_to(make("sl_6", {}, F(6, 0, 0, 0), F(0, 0, 0, 0), F(-5, 0, 0, 0), F(0, 50, 60, 40)), 4));
  v.push_back(touch_thumb_to(make("sl_7", {}, F(6, 0, 0, 0), F(0, 0, 0, 0), F(0, 50, 60, 40), F(-12, 0, 0, 0)), 3));
  v.push_back(touch_thumb_to(make("sl_8", {}, F(6, 0, 0, 0), F(0, 50, 60, 40), F(-5, 0, 0, 0), F(-12, 0, 0, 0)), 2));
  v.push_back(touch_thumb_to(make("sl_9", {}, F(0, 45, 55, 35), F(-1, 0, 0, 0), F(2, 0, 0, 0), F(6, 0, 0, 0)), 1));
  for (auto& p : v) p = clamp_to_limits(p);
  return v;
}

const std::vector<HandPose>& presets() {
  static const std::vector<HandPose> v = build_presets();
  return v;
}
}  // namespace

const std::vector<std::string>& hand_pose_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& p : presets()) n.push_back(p.name);
    return n;
  }();
  return names;
}

const HandPose& hand_pose(const std::string& name) {
  for (const auto& p : presets())
    if (p.name == name) return p;
  std::string known;
  for (const auto& n : hand_pose_names()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("unknown hand pose '" + name + "' (known: " + known + ")");
}

}  // namespace handsight::sim
