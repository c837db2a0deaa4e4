// Hand model: kinematics against the subject's own measurements, joint limits, presets,
// interpolation, mirroring and rigid placement.
#include <gtest/gtest.h>

#include <set>

#include <opencv2/calib3d.hpp>

#include "handsight/core/error.hpp"
#include "handsight/sim/hand.hpp"

using namespace handsight;
using namespace handsight::sim;

namespace {
double dist(const cv::Point3d& a, const cv::Point3d& b) { return cv::norm(a - b); }
const HandTransform kAtOrigin{cv::Matx33d::eye(), {0, 0, 0}};

double max_angle_difference(const HandPose& a, const HandPose& b) {
  double m = 0;
  for (int f = 0; f < 5; ++f) {
    m = std::max(m, std::abs(a.fingers[f].abduction - b.fingers[f].abduction));
    for (int j = 0; j < 3; ++j) m = std::max(m, std::abs(a.fingers[f].flex[j] - b.fingers[f].flex[j]));
  }
  return m;
}
}  // namespace

TEST(HandModel, KeypointNamesFollowTheUsualOrder) {
  const auto& n = hand_keypoint_names();
  ASSERT_EQ(n.size(), 21u);
  EXPECT_EQ(n[0], "wrist");
  EXPECT_EQ(n[4], "thumb_tip");
  EXPECT_EQ(n[5], "index_mcp");
  EXPECT_EQ(n[12], "middle_tip");
  EXPECT_EQ(n[20], "little_tip");
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(n[kFingertipKeypoints[i]].ends_with("_tip"));
}

TEST(HandModel, BoneLengthsEqualTheSubjectsInEveryPose) {
  for (int id : {0, 3, 17}) {
    const HandSubject s = HandSubject::make(id, HandSide::Right);
    const HandModel m(s);
    for (const auto& name : hand_pose_names()) {
      const auto k = m.keypoints3d(hand_pose(name), kAtOrigin);
      for (int f = 0; f < 5; ++f) {
        const int b = 1 + 4 * f;
        for (int j = 0; j < 3; ++j)
          EXPECT_NEAR(dist(k[b + j], k[b + j + 1]), s.phalanx[f][j], 1e-9) << name << " f" << f;
      }
      // Wrist -> middle MCP is the palm length; the palm centre is midway.
      EXPECT_NEAR(dist(k[0], k[9]), s.palm_length, 1e-9);
      EXPECT_NEAR(cv::norm(0.5 * (k[0] + k[9])), 0.0, 1e-9);
    }
  }
}

TEST(HandModel, JointLimitsClampNoBackwardBending) {
  HandPose p = hand_pose("open_palm");
  p.fingers[1].flex = {-40, -30, -20};  // bent backwards
  p.fingers[2].flex = {200, 300, 150};  // beyond full flexion
  p.fingers[3].abduction = 45;
  p.fingers[0].flex[2] = -60;
  const HandPose c = clamp_to_limits(p);
  const JointLimits& l = hand_joint_limits();
  EXPECT_EQ(c.fingers[1].flex[0], l.mcp.min);
  EXPECT_EQ(c.fingers[1].flex[1], 0.0);
  EXPECT_EQ(c.fingers[1].flex[2], 0.0);
  EXPECT_EQ(c.fingers[2].flex[0], l.mcp.max);
  EXPECT_EQ(c.fingers[2].flex[1], l.pip.max);
  EXPECT_EQ(c.fingers[2].flex[2], l.dip.max);
  EXPECT_EQ(c.fingers[3].abduction, l.finger_abduction.max);
  EXPECT_EQ(c.fingers[0].flex[2], l.thumb_ip.min);
  // The model clamps before posing: an over-bent pose renders as the clamped one.
  const HandModel m;
  const auto a = m.keypoints3d(p, kAtOrigin), b = m.keypoints3d(c, kAtOrigin);
  for (int i = 0; i < kHandKeypoints; ++i) EXPECT_NEAR(dist(a[i], b[i]), 0.0, 1e-12);
  // Every preset is within the limits already.
  for (const auto& n : hand_pose_names())
    EXPECT_EQ(max_angle_difference(hand_pose(n), clamp_to_limits(hand_pose(n))), 0.0) << n;
}

TEST(HandModel, FlexionCurlsTowardsThePalm) {
  const HandModel m;
  const auto open = m.keypoints3d(hand_pose("open_palm"), kAtOrigin);
  const auto fist = m.keypoints3d(hand_pose("fist"), kAtOrigin);
  for (int f = 1; f < 5; ++f) {
    const int tip = kFingertipKeypoints[f];
    EXPECT_NEAR(open[tip].z, 0.0, 1e-9);  // flat hand: in the palm plane
    EXPECT_LT(fist[tip].z, -8.0);         // curled towards the palm side (-z)
    EXPECT_LT(cv::norm(fist[tip]), 0.6 * cv::norm(open[tip]));
    EXPECT_LT(open[tip].y, open[1 + 4 * f].y);  // fingers point to -y
  }
}

TEST(HandModel, PresetsAreNamedDistinctAndComplete) {
  const auto& names = hand_pose_names();
  EXPECT_GE(names.size(), 20u);
  for (const char* n :
       {"open_palm", "fist", "point", "victory", "two",  "three", "four", "ok",   "thumbs_up", "pinch", "call",
        "rock",      "sl_0", "sl_1",  "sl_2",    "sl_3", "sl_4",  "sl_5", "sl_6", "sl_7",      "sl_8",  "sl_9"})
    EXPECT_NO_THROW(hand_pose(n)) << n;
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
  for (size_t i = 0; i < names.size(); ++i)
    for (size_t j = i + 1; j < names.size(); ++j)
      EXPECT_GT(max_angle_difference(hand_pose(names[i]), hand_pose(names[j])), 3.0) << names[i] << " vs " << names[j];
  for (const auto& n : names) EXPECT_EQ(hand_pose(n).name, n);
}

TEST(HandModel, ThumbTouchPresetsBringTheTipsTogether) {
  const HandModel m;
  const std::pair<const char*, int> touch[] = {{"ok", 8},    {"pinch", 8}, {"sl_9", 8},
                                               {"sl_8", 12}, {"sl_7", 16}, {"sl_6", 20}};
  for (const auto& [name, tip] : touch) {
    const auto k = m.keypoints3d(hand_pose(name), kAtOrigin);
    EXPECT_LT(dist(k[4], k[tip]), 22.0) << name;
  }
  const auto open = m.keypoints3d(hand_pose("open_palm"), kAtOrigin);
  EXPECT_GT(dist(open[4], open[8]), 60.0);
}

TEST(HandModel, UnknownPoseIsAnInputError) {
  EXPECT_THROW(hand_pose("jazz_hands"), InputError);
  try {
    hand_pose("jazz_hands");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("open_palm"), std::string::npos);  // lists the known names
  }
}

TEST(HandModel, InterpolationEndpointsAreThePresets) {
  const HandPose& a = hand_pose("fist");
  const HandPose& b = hand_pose("victory");
  EXPECT_EQ(max_angle_difference(interpolate(a, b, 0.0), a), 0.0);
  EXPECT_EQ(max_angle_difference(interpolate(a, b, 1.0), b), 0.0);
  EXPECT_EQ(interpolate(a, b, 0.0).name, "fist");
  EXPECT_EQ(interpolate(a, b, 1.0).name, "victory");
  EXPECT_EQ(max_angle_difference(interpolate(a, b, -3), a), 0.0);  // clamped
  const HandPose mid = interpolate(a, b, 0.5);
  for (int f = 0; f < 5; ++f)
    for (int j = 0; j < 3; ++j)
      EXPECT_DOUBLE_EQ(mid.fingers[f].flex[j], 0.5 * (a.fingers[f].flex[j] + b.fingers[f].flex[j]));
  // Smooth in time: small steps in t move the keypoints by small amounts.
  const HandModel m;
  auto prev = m.keypoints3d(a, kAtOrigin);
  for (int i = 1; i <= 20; ++i) {
    const auto cur = m.keypoints3d(interpolate(a, b, i / 20.0), kAtOrigin);
    for (int k = 0; k < kHandKeypoints; ++k)
      EXPECT_LT(dist(prev[k], cur[k]), 16.0);  // < 250 deg total over 20 steps on a ~95 mm finger
    prev = cur;
  }
}

TEST(HandModel, LeftHandIsTheMirrorImage) {
  const HandModel right(HandSubject::make(5, HandSide::Right)), left(HandSubject::make(5, HandSide::Left));
  const auto r = right.keypoints3d(hand_pose("ily"), kAtOrigin);
  const auto l = left.keypoints3d(hand_pose("ily"), kAtOrigin);
  for (int i = 0; i < kHandKeypoints; ++i) {
    EXPECT_NEAR(l[i].x, -r[i].x, 1e-9);
    EXPECT_NEAR(l[i].y, r[i].y, 1e-9);
    EXPECT_NEAR(l[i].z, r[i].z, 1e-9);
  }
  EXPECT_GT(r[4].x, 0);  // right hand, palm to the camera: thumb at image right
  EXPECT_LT(l[4].x, 0);
}

TEST(HandModel, TransformRotatesAboutThePalmCentre) {
  const HandModel m;
  HandTransform w;
  w.R = rotation_xyz_deg(30, -20, 45);
  w.t = {12, -40, 520};
  const PosedHand h = m.pose(hand_pose("three"), w);
  EXPECT_NEAR(cv::norm(h.palm_center - cv::Point3d(12, -40, 520)), 0.0, 1e-9);
  const auto local = m.keypoints3d(hand_pose("three"), kAtOrigin);
  for (int i = 0; i < kHandKeypoints; ++i) {
    const cv::Vec3d want = w.R * cv::Vec3d(local[i].x, local[i].y, local[i].z) + w.t;
    EXPECT_NEAR(cv::norm(cv::Vec3d(h.keypoints[i].x, h.keypoints[i].y, h.keypoints[i].z) - want), 0.0, 1e-9);
  }
  // rotation_xyz_deg is Rz * Ry * Rx: check against cv::Rodrigues of each axis.
  cv::Mat rx, ry, rz;
  cv::Rodrigues(cv::Vec3d(30 * CV_PI / 180, 0, 0), rx);
  cv::Rodrigues(cv::Vec3d(0, -20 * CV_PI / 180, 0), ry);
  cv::Rodrigues(cv::Vec3d(0, 0, 45 * CV_PI / 180), rz);
  const cv::Mat want = rz * ry * rx;
  EXPECT_LT(cv::norm(cv::Mat(w.R) - want), 1e-12);
  EXPECT_NEAR(cv::norm(h.palm_normal - w.R * cv::Vec3d(0, 0, -1)), 0.0, 1e-12);
}

TEST(HandModel, SubjectsVaryDeterministically) {
  std::set<int> lengths;
  for (int id = 1; id <= 30; ++id) {
    const HandSubject a = HandSubject::make(id, HandSide::Right), b = HandSubject::make(id, HandSide::Right);
    EXPECT_EQ(a.palm_length, b.palm_length);
    EXPECT_GE(a.hand_length(), 150.0);
    EXPECT_LE(a.hand_length(), 215.0);
    lengths.insert(static_cast<int>(a.hand_length()));
  }
  EXPECT_GT(lengths.size(), 15u);
  EXPECT_EQ(HandSubject::make(0, HandSide::Right).palm_length, HandSubject::standard().palm_length);
}
