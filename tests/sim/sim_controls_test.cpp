// The simulated camera's controls (sim: sources' Source::controls / set_control) against the
// imaging chain's model in closed form: exposure +1 EV and gain +6.02 dB double linear light,
// a white balance set for a warmer light scales red by (T / 6500)^0.9 and blue by the inverse;
// bad names and values are refused without changing anything; stereo pairs forward to both views.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <thread>

#include "handsight/core/error.hpp"
#include "handsight/io/sources.hpp"

using namespace handsight;

namespace {
double linear(uint8_t v) { return std::pow(v / 255.0, 2.2); }

/// Frame `index` of `spec` (a fresh source), with `control` set to `value` first when given.
Frame frame_at(const std::string& spec, int64_t index, const std::string& control = "", double value = 0) {
  auto src = open_source(spec);
  if (!control.empty()) src->set_control(control, value);
  Frame f;
  for (int64_t i = 0; i <= index; ++i) EXPECT_TRUE(src->read(f));
  return f;
}

/// Sum over the samples of channel `c` whose reference linear light times `factor` stays below
/// 0.9 (no clipping) of linear(changed) / sum of linear(reference): the factor the picture took.
double light_ratio(const cv::Mat& ref, const cv::Mat& changed, int c, double factor) {
  double a = 0, b = 0;
  for (int y = 0; y < ref.rows; ++y)
    for (int x = 0; x < ref.cols; ++x) {
      const double l = linear(ref.at<cv::Vec3b>(y, x)[c]);
      if (l * factor > 0.9 || l < 0.01) continue;
      a += l;
      b += linear(changed.at<cv::Vec3b>(y, x)[c]);
    }
  EXPECT_GT(a, 0) << "no unclipped samples";
  return b / a;
}

const SourceControl& find(const std::vector<SourceControl>& list, const std::string& name) {
  for (const auto& c : list)
    if (c.name == name) return c;
  throw std::runtime_error("no control " + name);
}
}  // namespace

TEST(SimControls, ListsExposureGainAndWhiteBalanceAtTheirDefaults) {
  auto src = open_source("sim:testpattern?frames=3");
  const auto list = src->controls();
  ASSERT_EQ(list.size(), 3u);
  const auto& e = find(list, "exposure");
  EXPECT_EQ(e.kind, SourceControl::Kind::Range);
  EXPECT_EQ(e.unit, "EV");
  EXPECT_EQ(e.value, 0);
  EXPECT_EQ(e.default_value, 0);
  EXPECT_LT(e.min, -1);
  EXPECT_GT(e.max, 1);
  EXPECT_EQ(find(list, "gain").value, 0);
  EXPECT_EQ(find(list, "white_balance").value, 6500);
  EXPECT_EQ(src->set_control("exposure", 1.5), 1.5);
  EXPECT_EQ(find(src->controls(), "exposure").value, 1.5);
}

TEST(SimControls, DefaultControlsLeaveTheFramesAsRendered) {
  // Setting every control to its default gives the very frames of an untouched source.
  const Frame a = frame_at("sim:glove?frames=5", 3);
  auto src = open_source("sim:glove?frames=5");
  for (const auto& c : src->controls()) src->set_control(c.name, c.default_value);
  Frame b;
  for (int i = 0; i <= 3; ++i) ASSERT_TRUE(src->read(b));
  EXPECT_EQ(cv::norm(a.color, b.color, cv::NORM_INF), 0.0);
}

TEST(SimControls, OneEvMoreExposureDoublesTheLinearLight) {
  const std::string spec = "sim:testpattern?frames=5&width=160&height=120";
  const Frame ref = frame_at(spec, 2), up = frame_at(spec, 2, "exposure", 1.0);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(light_ratio(ref.color, up.color, c, 2.0), 2.0, 0.04) << "channel " << c;
  // Mean brightness rises (what the browser test measures on the JPEGs).
  EXPECT_GT(cv::mean(up.color)[0], cv::mean(ref.color)[0] + 10);
  // And -1 EV halves it.
  const Frame down = frame_at(spec, 2, "exposure", -1.0);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(light_ratio(ref.color, down.color, c, 1.0), 0.5, 0.02) << "channel " << c;
}

TEST(SimControls, ExposureWorksInTheRigScenesOnBothViews) {
  // The mocap rig without sensor noise: its drift is the same in both renders of a frame.
  const std::string spec = "sim:mocap?frames=3&noise=0";
  const Frame ref = frame_at(spec, 1), up = frame_at(spec, 1, "exposure", 1.0);
  ASSERT_FALSE(ref.right.empty());
  EXPECT_NEAR(light_ratio(ref.color, up.color, 1, 2.0), 2.0, 0.05);
  EXPECT_NEAR(light_ratio(ref.right, up.right, 1, 2.0), 2.0, 0.05);
}

TEST(SimControls, SixDbOfGainDoublesTheLinearLight) {
  const std::string spec = "sim:testpattern?frames=3&width=160&height=120";
  const Frame ref = frame_at(spec, 1), up = frame_at(spec, 1, "gain", 20 * std::log10(2.0));
  EXPECT_NEAR(light_ratio(ref.color, up.color, 1, 2.0), 2.0, 0.04);
}

TEST(SimControls, WhiteBalanceForAWarmerLightTurnsThePictureBlue) {
  const std::string spec = "sim:testpattern?frames=3&width=160&height=120";
  const double t = 3250;  // half the scene's 6500 K
  const Frame ref = frame_at(spec, 1), wb = frame_at(spec, 1, "white_balance", t);
  const double red = std::pow(t / 6500, 0.9), blue = 1 / red;
  EXPECT_NEAR(light_ratio(ref.color, wb.color, 2, red), red, 0.02);  // BGR: 2 = red
  EXPECT_NEAR(light_ratio(ref.color, wb.color, 0, blue), blue, 0.04);
  EXPECT_NEAR(light_ratio(ref.color, wb.color, 1, 1.0), 1.0, 0.01);  // green untouched
}

TEST(SimControls, RefusesUnknownNamesNanAndValuesOutOfRangeAndKeepsTheValue) {
  auto src = open_source("sim:testpattern?frames=3");
  src->set_control("exposure", 0.5);
  try {
    src->set_control("shutter", 1);
    FAIL() << "an unknown control was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no camera control 'shutter'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("exposure"), std::string::npos) << "the known controls are listed";
  }
  EXPECT_THROW(src->set_control("exposure", std::numeric_limits<double>::quiet_NaN()), InputError);
  EXPECT_THROW(src->set_control("exposure", std::numeric_limits<double>::infinity()), InputError);
  try {
    src->set_control("exposure", 7);
    FAIL() << "an exposure out of range was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("exposure must be in [-3, 3] EV"), std::string::npos) << e.what();
  }
  EXPECT_EQ(find(src->controls(), "exposure").value, 0.5);
}

TEST(SimControls, SettingWhileAnotherThreadReadsIsSafeAndTakesEffect) {
  const std::string spec = "sim:testpattern?frames=-1&width=160&height=120";
  auto src = open_source(spec);
  std::atomic<bool> done{false};
  std::thread reader([&] {
    Frame f;
    for (int i = 0; i < 200; ++i) ASSERT_TRUE(src->read(f));
    done = true;
  });
  for (int i = 0; !done; ++i) src->set_control("exposure", (i % 7) * 0.25);
  reader.join();
  // From the next frame on, the last value set is what the frame shows.
  src->set_control("exposure", 1.0);
  Frame f;
  ASSERT_TRUE(src->read(f));  // frame 200
  const Frame want = frame_at(spec, 200, "exposure", 1.0);
  EXPECT_EQ(cv::norm(f.color, want.color, cv::NORM_INF), 0.0);
}

TEST(SimControls, StereoPairsForwardToBothViews) {
  const std::string one = "sim:testpattern?frames=3&width=160&height=120";
  auto pair = open_source("stereo:" + one + "," + one);
  const auto list = pair->controls();
  EXPECT_EQ(list.size(), 3u) << "controls both views have keep their names";
  EXPECT_EQ(pair->set_control("exposure", 1.0), 1.0);
  Frame f;
  ASSERT_TRUE(pair->read(f));
  const Frame ref = frame_at(one, 0);
  EXPECT_NEAR(light_ratio(ref.color, f.color, 1, 2.0), 2.0, 0.04);
  EXPECT_NEAR(light_ratio(ref.color, f.right, 1, 2.0), 2.0, 0.04);
  EXPECT_THROW(pair->set_control("exposure", 9), InputError);
}
