// The depth split (src/apps/mocap/depth_split.hpp) on a pair built with known disparities: a
// smooth skin-coloured disc (a hand) 1 m from the cameras in front of a textured skin-coloured
// backdrop 3 m away, one skin region in the mask. The oracle is the construction: after the
// split the disc is a region of its own (with the backdrop hidden beside it from the other
// camera), and the rest of the backdrop is gone from the mask.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "../../src/apps/mocap/depth_split.hpp"
#include "handsight/geometry/camera_model.hpp"

using namespace handsight;

namespace {

struct Scene {
  StereoRig rig;
  cv::Mat left, right, skin;  // skin: the whole frame, at 1/2
  std::array<cv::Mat, 2> small;  // the views at 1/2, as the skin stage makes them
  cv::Point disc_left{400, 300};
  int radius = 45;
  int d_backdrop = 0, d_disc = 0;
};

Scene make_scene() {
  Scene s;
  s.rig.left = s.rig.right = CameraModel::from_hfov({640, 480}, 62);
  s.rig.T = {-90, 0, 0};
  const double fb = s.rig.left.fx() * 90;
  s.d_backdrop = cvRound(fb / 3000), s.d_disc = cvRound(fb / 1000);
  // The backdrop: orange-brown with texture (knitted wool), wider than the frame so both views
  // see it shifted by its disparity.
  cv::RNG rng(7);
  cv::Mat noise(480, 640 + s.d_backdrop, CV_32FC3);
  rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(300));
  cv::Mat texture, wide;
  cv::GaussianBlur(noise, texture, {0, 0}, 3);  // threads a few pixels wide, about 25 levels of contrast
  cv::Mat(noise.size(), CV_32FC3, cv::Scalar(60, 110, 200)).copyTo(wide);
  wide += texture;
  wide.convertTo(wide, CV_8UC3);
  wide(cv::Rect(0, 0, 640, 480)).copyTo(s.left);  // a point at left x is at right x - d
  wide(cv::Rect(s.d_backdrop, 0, 640, 480)).copyTo(s.right);
  const cv::Scalar hand(90, 140, 215);
  cv::circle(s.left, s.disc_left, s.radius, hand, cv::FILLED, cv::LINE_AA);
  cv::circle(s.right, s.disc_left - cv::Point(s.d_disc, 0), s.radius, hand, cv::FILLED, cv::LINE_AA);
  s.skin = cv::Mat(240, 320, CV_8UC1, cv::Scalar(255));  // everything is skin-coloured
  cv::resize(s.left, s.small[0], {320, 240}, 0, 0, cv::INTER_AREA);
  cv::resize(s.right, s.small[1], {320, 240}, 0, 0, cv::INTER_AREA);
  return s;
}

TEST(MocapDepthSplit, AHandMergedWithATexturedBackdropBecomesARegionOfItsOwn) {
  Scene s = make_scene();
  ASSERT_GT(s.d_disc - s.d_backdrop, 20);
  MocapSkinOptions o;
  mocap::RegionBuilder builder;
  std::array<std::vector<MocapRegion>, 2> regions;
  builder.build(s.skin, {0, 0}, o, regions[0]);
  builder.build(s.skin, {0, 0}, o, regions[1]);
  ASSERT_EQ(regions[0].size(), 1u);  // one region: the frame
  mocap::DepthSplitStage split(o, 6, s.rig);
  mocap::SplitOutput out;
  split.run({.small = s.small,
             .regions = {&regions[0], &regions[1]},
             .skin = {s.skin, s.skin},
             .face = cv::Rect(100, 100, 40, 40),
             .head_depth_mm = 1000},
            out);
  EXPECT_EQ(out.split, 2);  // the frame-wide region of each view
  const double disc_area = CV_PI * s.radius * s.radius;
  // The left view: a region holding the disc's centre, about the disc's size.
  const MocapRegion* hand = nullptr;
  for (const auto& r : regions[0])
    if (r.box.contains(s.disc_left)) hand = &r;
  ASSERT_NE(hand, nullptr);
  EXPECT_TRUE(hand->split);  // marked: it starts no 3-D track by itself
  // The backdrop the right camera cannot see beside the disc (hidden behind it: a band as wide
  // as the two disparities differ, on the disc's left in the left view, its right in the right
  // view) finds no match and stays with it, as it does beside a real hand.
  const int band = s.d_disc - s.d_backdrop;
  const double most = disc_area + band * 2.0 * s.radius;
  EXPECT_GT(hand->area, 0.9 * disc_area);
  EXPECT_LT(hand->area, 1.1 * most);
  const cv::Rect disc(s.disc_left.x - s.radius, s.disc_left.y - s.radius, 2 * s.radius, 2 * s.radius);
  const cv::Rect with_band(disc.x - band, disc.y, disc.width + band, disc.height);
  const cv::Rect slack(with_band.x - 6, with_band.y - 6, with_band.width + 12, with_band.height + 12);
  EXPECT_EQ(hand->box & slack, hand->box) << hand->box;
  const cv::Rect core(disc.x + 3, disc.y + 3, disc.width - 6, disc.height - 6);  // the edge is antialiased
  EXPECT_EQ(hand->box & core, core) << hand->box;  // all of the disc
  // The right view: the same disc at its disparity, the band on its other side.
  const cv::Point disc_right = s.disc_left - cv::Point(s.d_disc, 0);
  const MocapRegion* hand_r = nullptr;
  for (const auto& r : regions[1])
    if (r.box.contains(disc_right)) hand_r = &r;
  ASSERT_NE(hand_r, nullptr);
  EXPECT_GT(hand_r->area, 0.9 * disc_area);
  EXPECT_LT(hand_r->area, 1.1 * most);
  const cv::Rect disc_r = disc - cv::Point(s.d_disc, 0);
  const cv::Rect slack_r(disc_r.x - 6, disc_r.y - 6, disc_r.width + band + 12, disc_r.height + 12);
  EXPECT_EQ(hand_r->box & slack_r, hand_r->box) << hand_r->box;
  // The backdrop is gone from the masks: at most a tenth of the frame is left beside the disc.
  for (int v = 0; v < 2; ++v) {
    const double left_px = cv::countNonZero(out.skin[v]) * 4.0;
    EXPECT_LT(left_px - disc_area, 0.1 * 640 * 480) << "view " << v;
  }
  // The input mask was not written (the stage copies it).
  EXPECT_EQ(cv::countNonZero(s.skin), 320 * 240);
}

TEST(MocapDepthSplit, WithoutAFaceOrAHeadDepthNothingIsSplit) {
  Scene s = make_scene();
  MocapSkinOptions o;
  mocap::RegionBuilder builder;
  std::array<std::vector<MocapRegion>, 2> regions;
  builder.build(s.skin, {0, 0}, o, regions[0]);
  builder.build(s.skin, {0, 0}, o, regions[1]);
  mocap::DepthSplitStage split(o, 6, s.rig);
  mocap::SplitOutput out;
  split.run({.small = s.small, .regions = {&regions[0], &regions[1]},
             .skin = {s.skin, s.skin}, .face = std::nullopt, .head_depth_mm = 1000},
            out);
  EXPECT_EQ(out.split, 0);
  split.run({.small = s.small, .regions = {&regions[0], &regions[1]},
             .skin = {s.skin, s.skin}, .face = cv::Rect(100, 100, 40, 40), .head_depth_mm = 0},
            out);
  EXPECT_EQ(out.split, 0);
  EXPECT_EQ(regions[0].size(), 1u);
  EXPECT_EQ(out.skin[0].data, s.skin.data);  // borrowed, not copied
  // Off by the option, too.
  o.split_far = false;
  mocap::DepthSplitStage off(o, 6, s.rig);
  off.run({.small = s.small, .regions = {&regions[0], &regions[1]},
           .skin = {s.skin, s.skin}, .face = cv::Rect(100, 100, 40, 40), .head_depth_mm = 1000},
          out);
  EXPECT_EQ(out.split, 0);
}

}  // namespace
