// sim:skin — truth against pixels and options.
#include <gtest/gtest.h>

#include <set>

#include "handsight/core/error.hpp"
#include "handsight/sim/engine/render.hpp"
#include "handsight/sim/hand.hpp"
#include "sim_test_util.hpp"

using namespace handsight;
using namespace handsight::sim;
using simtest::open_scene;
using simtest::render;

TEST(SkinScene, TwoHandsLeftAndRightWithConsistentTruth) {
  auto s = open_scene("sim:skin?seed=3");
  const CameraModel cam = simtest::camera_of(*s);
  const Frame f = render(*s, 4);
  ASSERT_EQ(f.color.size(), cv::Size(640, 480));
  const auto& hands = f.truth["hands"];
  ASSERT_EQ(hands.size(), 2u);
  EXPECT_EQ(hands[0]["side"], "right");
  EXPECT_EQ(hands[1]["side"], "left");
  for (const auto& h : hands) {
    EXPECT_NO_THROW(hand_pose(h["pose"].get<std::string>()));
    ASSERT_EQ(h["keypoints2d"].size(), 21u);
    ASSERT_EQ(h["fingertips3d"].size(), 5u);
    for (int j = 0; j < 5; ++j) {
      const auto& p3 = h["fingertips3d"][j];
      const cv::Point2d p = cam.project({p3[0].get<double>(), p3[1].get<double>(), p3[2].get<double>()});
      EXPECT_NEAR(p.x, h["keypoints2d"][kFingertipKeypoints[j]][0].get<double>(), 1e-6);
      EXPECT_NEAR(p.y, h["keypoints2d"][kFingertipKeypoints[j]][1].get<double>(), 1e-6);
    }
    EXPECT_GT(h["pixels"].get<int>(), 0);
  }
  EXPECT_TRUE(f.truth["person"].contains("tone"));
}

TEST(SkinScene, MaskCountAndBoxAgreeWithTheSkinPixels) {
  // One hand, realism off: every palm-side joint keypoint of the hand lies inside its box and
  // shows a skin colour (red > green > blue, as every skin tone), and the mask count fits the box.
  auto s = open_scene("sim:skin?seed=8&hands=1&noise=0&drift=0&blur=0&clutter=0");
  int checked = 0;
  for (int64_t i = 0; i < 30; i += 3) {
    const Frame f = render(*s, i);
    const auto& h = f.truth["hands"][0];
    if (!h["in_frame"].get<bool>()) continue;
    const auto& b = h["bbox"];
    const cv::Rect box(b[0], b[1], b[2], b[3]);
    EXPECT_LE(h["pixels"].get<int>(), box.area());
    EXPECT_GT(h["pixels"].get<int>(), box.area() / 12);
    for (int k : {0, 5, 9, 13, 17}) {
      const cv::Point p(static_cast<int>(std::lround(h["keypoints2d"][k][0].get<double>())),
                        static_cast<int>(std::lround(h["keypoints2d"][k][1].get<double>())));
      EXPECT_TRUE(cv::Rect(box.x - 2, box.y - 2, box.width + 4, box.height + 4).contains(p)) << i << " kp " << k;
    }
    const cv::Point c(static_cast<int>(std::lround(h["center"][0].get<double>())),
                      static_cast<int>(std::lround(h["center"][1].get<double>())));
    const cv::Vec3b px = f.color.at<cv::Vec3b>(c);
    EXPECT_GT(px[2], px[1]) << i;
    EXPECT_GT(px[1], px[0]) << i;
    ++checked;
  }
  EXPECT_GE(checked, 5);
}

TEST(SkinScene, OptionsSelectToneHandsAndPose) {
  auto s = open_scene("sim:skin?tone=5&hands=1&pose=victory&subject=3");
  for (int64_t i : {0, 200, 450}) {
    const Frame f = render(*s, i);
    EXPECT_EQ(f.truth["person"]["tone"], skin_tones()[5].name);
    EXPECT_EQ(f.truth["person"]["subject"], 3);
    ASSERT_EQ(f.truth["hands"].size(), 1u);
    EXPECT_EQ(f.truth["hands"][0]["pose"], "victory");
  }
  // By default each segment is a new person: tones vary over a long stream.
  auto d = open_scene("sim:skin?seed=1&width=160&height=120&segment=5");
  std::set<std::string> tones, poses;
  for (int64_t i = 0; i < 200; i += 5) {
    const Frame f = render(*d, i);
    tones.insert(f.truth["person"]["tone"].get<std::string>());
    poses.insert(f.truth["hands"][0]["pose"].get<std::string>());
  }
  EXPECT_GE(tones.size(), 4u);
  EXPECT_GE(poses.size(), 10u);
}

TEST(SkinScene, BadOptionsAreInputErrors) {
  for (const char* bad : {"sim:skin?tone=6", "sim:skin?hands=3", "sim:skin?pose=nope", "sim:skin?glove=1",
                          "sim:skin?blur=2", "sim:skin?segment=0", "sim:skin?tone=1.5"})
    EXPECT_THROW(open_scene(bad), InputError) << bad;
}
