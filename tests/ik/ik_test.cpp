// The IK module against the formulas written out directly: the shortest arc, the look-at cone,
// two-bone IK by the law of cosines with limits, Euler angles, the skeleton and its BVH.
#include <cmath>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "handsight/core/error.hpp"
#include "handsight/ik/ik.hpp"
#include "handsight/ik/skeleton.hpp"

namespace handsight::ik {
namespace {

constexpr double kPi = 3.14159265358979323846;

cv::Vec3d random_unit(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  cv::Vec3d v(n(rng), n(rng), n(rng));
  return v / cv::norm(v);
}

void expect_rotation(const cv::Matx33d& R) {
  const cv::Matx33d I = R.t() * R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(I(i, j), i == j ? 1 : 0, 1e-9);
  EXPECT_NEAR(cv::determinant(R), 1, 1e-9);
}

TEST(ShortestArc, MapsFromOntoToWithTheAngleBetweenThem) {
  std::mt19937 rng(3);
  for (int k = 0; k < 200; ++k) {
    const cv::Vec3d a = random_unit(rng), b = random_unit(rng);
    const cv::Matx33d R = shortest_arc(a * 3.0, b * 0.5);
    expect_rotation(R);
    const cv::Vec3d Ra = R * a;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(Ra[i], b[i], 1e-9);
    // Least angle: the rotation angle (from the trace) equals the angle between a and b,
    // and the axis is a x b (fixed by R).
    const double angle = std::acos(std::clamp((cv::trace(R) - 1) / 2, -1.0, 1.0));
    EXPECT_NEAR(angle, std::acos(std::clamp(a.dot(b), -1.0, 1.0)), 1e-7);
    const cv::Vec3d axis = a.cross(b) / cv::norm(a.cross(b));
    const cv::Vec3d Raxis = R * axis;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(Raxis[i], axis[i], 1e-9);
  }
}

TEST(ShortestArc, AntiparallelAndDegenerateInputs) {
  const cv::Vec3d a(0, 0, 1);
  const cv::Matx33d R = shortest_arc(a, -a);
  expect_rotation(R);
  const cv::Vec3d Ra = R * a;
  EXPECT_NEAR(Ra[2], -1, 1e-12);
  const cv::Matx33d I = shortest_arc({0, 0, 0}, a);
  EXPECT_EQ(I, cv::Matx33d::eye());
  EXPECT_EQ(shortest_arc(a, a), cv::Matx33d::eye());
}

TEST(LookAt, InsideTheConeFacesTheTargetOutsideStopsAtTheRim) {
  const cv::Vec3d fwd(0, 0, 1);
  for (double deg : {0.0, 10.0, 45.0, 59.9, 60.1, 90.0, 150.0, 179.0}) {
    const double t = deg * kPi / 180;
    const cv::Vec3d target(std::sin(t), 0, std::cos(t));
    const LookAt la = look_at(fwd, target * 2000.0, 120);
    expect_rotation(la.rotation);
    const double reached = std::acos(std::clamp(la.direction.dot(fwd), -1.0, 1.0)) * 180 / kPi;
    if (deg <= 60) {
      EXPECT_FALSE(la.clamped) << deg;
      EXPECT_NEAR(reached, deg, 1e-7);
      EXPECT_NEAR(la.direction[0], target[0], 1e-9);
    } else {
      EXPECT_TRUE(la.clamped) << deg;
      EXPECT_NEAR(reached, 60, 1e-7) << deg;  // half of the 120° cone
      // Still turned toward the target: in the plane of forward and target, on its side.
      EXPECT_GT(la.direction[0], 0);
      EXPECT_NEAR(la.direction[1], 0, 1e-12);
    }
  }
  // Straight behind: clamped to the rim, finite.
  const LookAt back = look_at(fwd, -fwd, 120);
  EXPECT_TRUE(back.clamped);
  EXPECT_NEAR(back.angle_deg, 60, 1e-9);
  EXPECT_TRUE(std::isfinite(back.direction[0]));
}

TEST(TwoBone, ReachesReachableTargetsBelowAMillimetre) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  const double a = 320, b = 350;
  const cv::Vec3d root(100, 1400, -50);
  const TwoBoneLimits lim{.elbow_min_deg = 10, .elbow_max_deg = 180, .swivel_min_deg = -90, .swivel_max_deg = 90};
  for (int k = 0; k < 500; ++k) {
    // Reachable within the elbow limit: |a - b| < c' where the elbow is at least 10°.
    const double cmin = std::sqrt(a * a + b * b - 2 * a * b * std::cos(10 * kPi / 180));
    const double c = cmin + 1 + u(rng) * (a + b - cmin - 2);
    const cv::Vec3d target = root + c * random_unit(rng);
    const double swivel = -80 + 160 * u(rng);
    const TwoBone r = two_bone(root, a, b, target, {0, -1, -0.3}, swivel, lim);
    EXPECT_LT(r.error, 1.0) << k;
    EXPECT_TRUE(r.reached);
    EXPECT_FALSE(r.stretched);
    EXPECT_NEAR(cv::norm(r.mid - root), a, 1e-6);
    EXPECT_NEAR(cv::norm(r.end - r.mid), b, 1e-6);
    // The law of cosines, directly: the inner elbow angle.
    const double x = std::acos((a * a + b * b - c * c) / (2 * a * b)) * 180 / kPi;
    EXPECT_NEAR(r.elbow_deg, x, 1e-6);
    const cv::Vec3d u1 = (root - r.mid) / a, u2 = (r.end - r.mid) / b;
    EXPECT_NEAR(std::acos(std::clamp(u1.dot(u2), -1.0, 1.0)) * 180 / kPi, x, 1e-5);
  }
}

TEST(TwoBone, SwivelTurnsTheElbowAboutTheAxisFromThePole) {
  const cv::Vec3d root(0, 0, 0), target(0, 0, 500), pole(0, -1, 0);
  const TwoBone r0 = two_bone(root, 300, 300, target, pole, 0);
  EXPECT_LT(r0.mid[1], 0);  // bent toward the pole
  EXPECT_NEAR(r0.mid[0], 0, 1e-9);
  const TwoBone r90 = two_bone(root, 300, 300, target, pole, 90);
  // A quarter turn about +z takes -y to +x.
  EXPECT_NEAR(r90.mid[1], 0, 1e-9);
  EXPECT_NEAR(r90.mid[0], -r0.mid[1], 1e-9);
  EXPECT_LT(r90.error, 1e-6);
}

TEST(TwoBone, LimitsAreRespected) {
  const TwoBoneLimits lim{.elbow_min_deg = 40, .elbow_max_deg = 170, .swivel_min_deg = -20, .swivel_max_deg = 30};
  const cv::Vec3d root(0, 0, 0);
  // Too close for a 40° elbow: the elbow stops at 40°, the hand short of the target.
  const TwoBone close = two_bone(root, 300, 300, {0, 0, 50}, {0, -1, 0}, 0, lim);
  EXPECT_NEAR(close.elbow_deg, 40, 1e-9);
  const double span = std::sqrt(2 * 300.0 * 300 * (1 - std::cos(40 * kPi / 180)));
  EXPECT_NEAR(cv::norm(close.end - root), span, 1e-6);
  EXPECT_FALSE(close.reached);
  // Nearly straight: never past 170°.
  const TwoBone far = two_bone(root, 300, 300, {0, 0, 599}, {0, -1, 0}, 0, lim);
  EXPECT_NEAR(far.elbow_deg, 170, 1e-9);
  // Swivel clamped into [-20, 30].
  EXPECT_NEAR(two_bone(root, 300, 300, {0, 0, 400}, {0, -1, 0}, 80, lim).swivel_deg, 30, 1e-12);
  EXPECT_NEAR(two_bone(root, 300, 300, {0, 0, 400}, {0, -1, 0}, -80, lim).swivel_deg, -20, 1e-12);
}

TEST(TwoBone, UnreachableTargetsStretchTowardThemWithoutNaN) {
  const cv::Vec3d root(10, 20, 30);
  for (const cv::Vec3d& t : {cv::Vec3d(2000, 0, 0), cv::Vec3d(10, 20, 30), cv::Vec3d(0, -1e9, 0)}) {
    const TwoBone r = two_bone(root, 300, 280, t, {0, -1, 0}, 0);
    for (int i = 0; i < 3; ++i) EXPECT_TRUE(std::isfinite(r.mid[i]) && std::isfinite(r.end[i]));
    EXPECT_NEAR(cv::norm(r.mid - root), 300, 1e-6);
    EXPECT_NEAR(cv::norm(r.end - r.mid), 280, 1e-6);
  }
  const TwoBone far = two_bone(root, 300, 280, {2000, 20, 30}, {0, -1, 0}, 0);
  EXPECT_TRUE(far.stretched);
  EXPECT_NEAR(far.end[0], 10 + 580, 1e-6);  // straight along the axis
  EXPECT_NEAR(far.error, 2000 - 10 - 580, 1e-6);
}

TEST(Euler, ZxyRoundTripAndTheBvhOrder) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-170, 170), ux(-85, 85);
  for (int k = 0; k < 200; ++k) {
    const double z = u(rng), x = ux(rng), y = u(rng);
    const cv::Matx33d R = from_euler_zxy_deg(z, x, y);
    const cv::Vec3d e = euler_zxy_deg(R);
    EXPECT_NEAR(e[0], z, 1e-7);
    EXPECT_NEAR(e[1], x, 1e-7);
    EXPECT_NEAR(e[2], y, 1e-7);
  }
  // Rz(90) alone takes x to y.
  const cv::Vec3d v = from_euler_zxy_deg(90, 0, 0) * cv::Vec3d(1, 0, 0);
  EXPECT_NEAR(v[1], 1, 1e-12);
}

// Synthetic calibration pose of a body of known height, from the same ratios written out.
TEST(Skeleton, CalibrationPoseRecoversTheLengths) {
  const double H = 1800;
  const BodyLengths truth = BodyLengths::from_height(H);
  // Camera frame: face 1500 mm away; arms straight forward at shoulder height.
  const cv::Point3d face(20, -100, 1500);
  const double shoulder_y = face.y + truth.neck + truth.head_up;
  const double shoulder_z = face.z + truth.head_forward;
  const cv::Point3d left(20 + truth.clavicle, shoulder_y, shoulder_z - truth.arm());
  const cv::Point3d right(20 - truth.clavicle, shoulder_y, shoulder_z - truth.arm());
  const BodyLengths got = calibrate_lengths(face, left, right);
  EXPECT_NEAR(got.upper_arm, truth.upper_arm, 1e-6);
  EXPECT_NEAR(got.forearm, truth.forearm, 1e-6);
  EXPECT_NEAR(got.clavicle, truth.clavicle, 1e-6);
  EXPECT_NEAR(got.spine, truth.spine, 1e-6);
  EXPECT_NEAR(got.neck + got.head_up, truth.neck + truth.head_up, 1e-6);
  // Not the pose: a clear error naming what is off.
  try {
    calibrate_lengths(face, cv::Point3d(300, 200, 1490), cv::Point3d(-300, 200, 1490));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("in front of the face"), std::string::npos) << e.what();
  }
}

TEST(Skeleton, SolvedPoseReachesItsTargetsAndKeepsBoneLengths) {
  Skeleton sk(BodyLengths::from_height(1750));
  const auto& L = sk.lengths();
  SkeletonPose pose;
  const cv::Point3d face(30, -120, 1200);
  const cv::Point3d left(260, 150, 900), right(-200, 120, 850);
  sk.solve(face, left, right, pose);
  EXPECT_LT(pose.head_error_mm, 1e-6);
  EXPECT_LT(pose.hand_error_mm[0], 1.0);
  EXPECT_LT(pose.hand_error_mm[1], 1.0);
  EXPECT_NEAR(cv::norm(pose.position[kLeftForeArm] - pose.position[kLeftArm]), L.upper_arm, 1e-6);
  EXPECT_NEAR(cv::norm(pose.position[kRightHand] - pose.position[kRightForeArm]), L.forearm, 1e-6);
  EXPECT_NEAR(cv::norm(pose.position[kHead] - pose.position[kNeck]), L.neck, 1e-6);
  // Globals are products of locals down the chain (what a BVH player recomputes).
  for (int j = 0; j < kJointCount; ++j) {
    cv::Matx33d G = cv::Matx33d::eye();
    std::vector<int> chain;
    for (int k = j; k >= 0; k = joint_parent(k)) chain.insert(chain.begin(), k);
    for (int k : chain) G = G * pose.local[k];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(G(r, c), pose.global[j](r, c), 1e-9) << joint_name(j);
  }
  // The left forearm's world position, recomputed the BVH way from the root and the offsets.
  cv::Vec3d p(pose.root_skeleton.x, pose.root_skeleton.y, pose.root_skeleton.z);
  const cv::Vec3d root_cam(pose.position[kHips].x, -pose.position[kHips].y, -pose.position[kHips].z);
  for (int k : {kSpine, kLeftShoulder, kLeftArm, kLeftForeArm}) p += pose.global[joint_parent(k)] * sk.offset(k);
  const cv::Vec3d fore_cam(pose.position[kLeftForeArm].x, -pose.position[kLeftForeArm].y,
                           -pose.position[kLeftForeArm].z);
  const cv::Vec3d want =
      fore_cam - root_cam + cv::Vec3d(pose.root_skeleton.x, pose.root_skeleton.y, pose.root_skeleton.z);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(p[i], want[i], 1e-6);
  // An unreachable hand stretches the arm: finite, flagged.
  sk.solve(face, {3000, 0, 0}, right, pose);
  EXPECT_TRUE(pose.stretched[0]);
  EXPECT_TRUE(std::isfinite(pose.position[kLeftHand].x));
}

TEST(Bvh, HierarchyAndMotionLines) {
  Skeleton sk(BodyLengths::from_height(1700));
  BvhRecorder rec(sk, 1.0 / 30);
  SkeletonPose pose;
  for (int i = 0; i < 4; ++i) {
    sk.solve({0, -100, 1200}, {250, 100.0 + i * 10, 900}, {-250, 100, 900}, pose);
    rec.add(pose);
  }
  const std::string t = rec.text();
  EXPECT_EQ(t.rfind("HIERARCHY\nROOT Hips\n", 0), 0u);
  EXPECT_NE(t.find("Frames: 4\nFrame Time: 0.033333\n"), std::string::npos);
  size_t joints = 0;
  for (size_t at = 0; (at = t.find("CHANNELS", at)) != std::string::npos; ++at) ++joints;
  EXPECT_EQ(joints, static_cast<size_t>(kJointCount));
  // Each motion line: 6 + 3 per other joint numbers.
  const std::string motion = t.substr(t.find("Frame Time"));
  const std::string line =
      motion.substr(motion.find('\n') + 1, motion.find('\n', motion.find('\n') + 1) - motion.find('\n') - 1);
  std::istringstream in(line);
  int n = 0;
  for (double v; in >> v;) ++n;
  EXPECT_EQ(n, 6 + 3 * (kJointCount - 1));
  EXPECT_THROW(BvhRecorder(sk, 0), InputError);
}

}  // namespace
}  // namespace handsight::ik
