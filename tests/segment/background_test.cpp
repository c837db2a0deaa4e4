// Background model + motion gating on synthetic frames: static glove-coloured clutter vanishes
// from the blobs, a moving patch survives, a patch that comes to rest on the clutter still counts.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "handsight/blobs/color_blobs.hpp"
#include "handsight/core/error.hpp"
#include "handsight/segment/background.hpp"

using namespace handsight;

namespace {

Palette palette() {
  Palette p;
  p.colors = {{"red", 0, 5, 0.3, 1, 0.2, 1}, {"blue", 240, 5, 0.3, 1, 0.2, 1}};
  return p;
}

const cv::Scalar kRed(30, 30, 220), kBlue(220, 60, 30);

// A scene: grey textured background, a big static red poster (clutter, larger than the patch)
// and a small static blue box; optionally the "glove" (white disc with a red patch) at `glove`.
cv::Mat scene(int frame, const cv::Point* glove, uint64_t seed = 3) {
  cv::Mat img(240, 320, CV_8UC3);
  cv::RNG rng(seed * 1000 + uint64_t(frame));
  cv::Mat base(240, 320, CV_8UC3, cv::Scalar(120, 125, 128));
  cv::Mat noise(240, 320, CV_16SC3);
  rng.fill(noise, cv::RNG::NORMAL, 0, 2);  // sensor noise, different each frame
  cv::Mat b16;
  base.convertTo(b16, CV_16SC3);
  b16 += noise;
  b16.convertTo(img, CV_8UC3);
  cv::rectangle(img, cv::Rect(200, 40, 60, 50), kRed, cv::FILLED);   // 3000 px red poster
  cv::rectangle(img, cv::Rect(30, 180, 20, 20), kBlue, cv::FILLED);  // blue box
  if (glove) {
    cv::circle(img, *glove, 26, cv::Scalar(240, 240, 240), cv::FILLED);
    cv::circle(img, *glove, 12, kRed, cv::FILLED);  // ~450 px red patch
  }
  return img;
}

}  // namespace

TEST(BackgroundModel, StaticClutterDisappearsMovingPatchSurvives) {
  const ColorLut lut(palette());
  BackgroundConfig cfg;
  cfg.learn_frames = 20;
  BackgroundModel bg(lut, cfg);
  ColorBlobExtractor ex(lut);
  std::vector<ColorBlob> blobs;
  for (int f = 0; f < 20; ++f) {
    EXPECT_TRUE(bg.learning());
    bg.update(scene(f, nullptr));
    EXPECT_EQ(cv::countNonZero(bg.mask()), bg.mask().total() * 1);  // all open while learning
  }
  EXPECT_FALSE(bg.learning());
  EXPECT_GT(bg.clutter_count(), 0);
  // Clutter only: with the mask the red poster and blue box are gone; without it they are found.
  const cv::Mat still = scene(20, nullptr);
  bg.update(still);
  ex.process(still, blobs);
  EXPECT_EQ(blobs[0].area, 3000);
  EXPECT_EQ(blobs[1].area, 400);
  ex.process(still, blobs, bg.mask());
  EXPECT_EQ(blobs[0].area, 0);
  EXPECT_EQ(blobs[1].area, 0);
  // The glove moves across the frame (away from the poster): its patch is the red blob.
  for (int f = 21; f < 61; ++f) {
    const cv::Point g(40 + 3 * (f - 21), 100);
    const cv::Mat img = scene(f, &g);
    bg.update(img);
    ex.process(img, blobs, bg.mask());
    ASSERT_GT(blobs[0].area, 400) << f;
    EXPECT_NEAR(blobs[0].centroid.x, g.x, 0.5) << f;
    EXPECT_NEAR(blobs[0].centroid.y, g.y, 0.5) << f;
    EXPECT_EQ(blobs[1].area, 0) << f;  // the static blue box stays suppressed
  }
}

TEST(BackgroundModel, GloveRestingOnClutterStillCounts) {
  const ColorLut lut(palette());
  BackgroundConfig cfg;
  cfg.learn_frames = 10;
  BackgroundModel bg(lut, cfg);
  ColorBlobExtractor ex(lut);
  std::vector<ColorBlob> blobs;
  for (int f = 0; f < 10; ++f) bg.update(scene(f, nullptr));
  // The glove (white disc, blue patch at its centre-top, red patch below) slides onto the lower
  // edge of the red poster and rests there for 50 frames: the blue patch lies on the poster.
  cv::Point g(100, 95);
  for (int f = 10; f < 90; ++f) {
    if (f < 40) g.x = 100 + 4 * (f - 10) - (f - 10) / 6;  // ends at x = 211
    cv::Mat img = scene(f, nullptr);
    const cv::Point blue_c = g + cv::Point(0, -12), red_c = g + cv::Point(0, 13);
    cv::circle(img, g, 26, cv::Scalar(240, 240, 240), cv::FILLED);
    cv::circle(img, blue_c, 9, kBlue, cv::FILLED);
    cv::circle(img, red_c, 8, kRed, cv::FILLED);
    bg.update(img);
    ex.process(img, blobs, bg.mask());
    ASSERT_GT(blobs[0].area, 150) << f;
    ASSERT_GT(blobs[1].area, 200) << f;
    // The red patch is not confused with the (bigger) poster; the blue patch on the poster and
    // not the static blue box is the blue blob, moving and resting alike.
    EXPECT_LT(cv::norm(blobs[0].centroid - cv::Point2d(red_c)), 0.5) << f;
    EXPECT_LT(cv::norm(blobs[1].centroid - cv::Point2d(blue_c)), 0.5) << f;
    EXPECT_LT(blobs[0].area, 260) << f;
  }
  EXPECT_GT(bg.per_pixel_count(), 0);  // the covered poster cells are masked pixel by pixel
  // Once the glove leaves, the poster and the box are suppressed again.
  for (int f = 90; f < 95; ++f) {
    const cv::Mat img = scene(f, nullptr);
    bg.update(img);
    ex.process(img, blobs, bg.mask());
  }
  EXPECT_EQ(blobs[0].area, 0);
  EXPECT_EQ(blobs[1].area, 0);
}

TEST(BackgroundModel, ClutterThatKeepsMovingIsNotLearned) {
  const ColorLut lut(palette());
  BackgroundConfig cfg;
  cfg.learn_frames = 20;
  BackgroundModel bg(lut, cfg);
  for (int f = 0; f < 20; ++f) {
    cv::Mat img(120, 160, CV_8UC3, cv::Scalar(120, 120, 120));
    cv::circle(img, cv::Point(20 + 5 * f, 60), 10, kRed, cv::FILLED);  // moves every frame
    bg.update(img);
  }
  EXPECT_EQ(bg.clutter_count(), 0);
}

namespace {

/// The scene with the red poster hidden behind a grey board (another grey than the backdrop).
cv::Mat hidden_poster(int frame) {
  cv::Mat img = scene(frame, nullptr);
  cv::rectangle(img, cv::Rect(190, 30, 80, 70), cv::Scalar(150, 150, 150), cv::FILLED);
  return img;
}

/// Red blob pixels of `img` the model's mask lets through.
int red_through_mask(const ColorLut& lut, const BackgroundModel& bg, const cv::Mat& img) {
  ColorBlobExtractor ex(lut);
  std::vector<ColorBlob> blobs;
  ex.process(img, blobs, bg.mask());
  return blobs[0].area;
}

}  // namespace

TEST(BackgroundModel, AnObjectHiddenWhileLearningIsLearnedLateAwayFromTheGlove) {
  // The poster is hidden while the model learns, then uncovered and left still. Learned only at
  // the start, it stays open for good; with late_frames it is masked once it has held still for
  // that many frames - but not while it lies in the caller's keep-out box (the glove's place).
  const ColorLut lut(palette());
  for (const int late : {0, 10}) {
    for (const bool keep_out : {false, true}) {
      SCOPED_TRACE("late_frames " + std::to_string(late) + (keep_out ? ", poster kept out" : ""));
      BackgroundConfig cfg;
      cfg.learn_frames = 10;
      cfg.late_frames = late;
      BackgroundModel bg(lut, cfg);
      for (int f = 0; f < 10; ++f) bg.update(hidden_poster(f));
      const int clutter_at_start = bg.clutter_count();
      const cv::Rect box = keep_out ? cv::Rect(180, 20, 100, 90) : cv::Rect();
      int first_masked = -1;
      for (int f = 10; f < 60; ++f) {
        const cv::Mat img = scene(f, nullptr);
        bg.update(img, box);
        const int red = red_through_mask(lut, bg, img);
        if (f == 10) {
          EXPECT_EQ(red, 3000);  // just uncovered: open
        }
        if (red == 0 && first_masked < 0) first_masked = f;
      }
      if (late == 0 || keep_out) {
        EXPECT_EQ(first_masked, -1);
        EXPECT_EQ(bg.clutter_count(), clutter_at_start);
      } else {
        // The count starts at the first frame after learning: 10 still frames later, at frame
        // 19, the cells are clutter, suppressed from the next frame on.
        EXPECT_GE(first_masked, 19);
        EXPECT_LE(first_masked, 21);
        EXPECT_GT(bg.clutter_count(), clutter_at_start);
      }
    }
  }
}

TEST(BackgroundModel, ClutterWhoseLookChangedIsLearnedAgain) {
  // After learning, the poster's red turns darker (the light changed) and stays so: its cells
  // differ from what was learned, so they are masked pixel by pixel and every pixel differs by
  // more than pixel_threshold - the poster is let through for good. With late_frames the new
  // look is learned and the poster is suppressed again.
  const ColorLut lut(palette());
  for (const int late : {0, 10}) {
    SCOPED_TRACE("late_frames " + std::to_string(late));
    BackgroundConfig cfg;
    cfg.learn_frames = 10;
    cfg.late_frames = late;
    BackgroundModel bg(lut, cfg);
    for (int f = 0; f < 10; ++f) bg.update(scene(f, nullptr));
    const cv::Scalar dark_red(20, 20, 150);
    int red = -1;
    for (int f = 10; f < 40; ++f) {
      cv::Mat img = scene(f, nullptr);
      cv::rectangle(img, cv::Rect(200, 40, 60, 50), dark_red, cv::FILLED);
      bg.update(img);
      red = red_through_mask(lut, bg, img);
      if (f == 10) {
        EXPECT_GT(red, 2000);
      }
    }
    if (late == 0) {
      EXPECT_GT(red, 2000);
    } else {
      EXPECT_EQ(red, 0);
    }
  }
}

TEST(BackgroundModel, BadConfigIsAnInputError) {
  const ColorLut lut(palette());
  BackgroundConfig cfg;
  cfg.cell = 1;
  EXPECT_THROW(BackgroundModel(lut, cfg), InputError);
  cfg = BackgroundConfig{};
  cfg.static_ratio = 0;
  EXPECT_THROW(BackgroundModel(lut, cfg), InputError);
  cfg = BackgroundConfig{};
  cfg.late_frames = -1;
  EXPECT_THROW(BackgroundModel(lut, cfg), InputError);
  BackgroundModel ok(lut);
  EXPECT_THROW(ok.update(cv::Mat()), InputError);
}
