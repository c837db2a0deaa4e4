// Stereo pairs whose views drift apart (issue 17): resynchronised, warned, counted.
#include <gtest/gtest.h>

#include "fault_run.hpp"
#include "handsight/core/error.hpp"
#include "handsight/io/resilient_source.hpp"
#include "handsight/io/stereo_source.hpp"

using namespace handsight;
using namespace handsight::testing;

TEST(StereoFaults, AViewThatSlipsAFrameIsResynchronisedNotMispaired) {
  FaultScript slip;
  slip.skip_at = {{10, 1}};  // the right view loses its frame 10: from then on it is one ahead
  auto src = make_stereo_source("stereo:test", std::make_unique<PatternSource>(30, false),
                                std::make_unique<FaultSource>(std::make_unique<PatternSource>(30, false), slip));
  RecordingApp app;
  const auto r = run(*src, app);
  EXPECT_TRUE(r.stats.error.empty()) << r.stats.error;
  ASSERT_EQ(app.seen.size(), 29u);  // the left frame 10 had no partner and was dropped
  for (const auto& s : app.seen) EXPECT_EQ(s.picture, s.right) << "pair " << s.index;
  ASSERT_EQ(r.count("stereo_drift"), 1);
  const auto w = r.warnings("stereo_drift");
  ASSERT_EQ(w.size(), 1u);
  const auto msg = w[0].data.at("message").get<std::string>();
  EXPECT_NE(msg.find("33.3 ms apart"), std::string::npos) << msg;
  EXPECT_NE(msg.find("the right view ahead"), std::string::npos) << msg;
  EXPECT_NE(msg.find("dropped 1 left and 0 right"), std::string::npos) << msg;
}

TEST(StereoFaults, WithoutResynchronisingTheSamePairsWouldBeWrong) {
  // The check above can fail: pairing by order alone mispairs every frame after the slip.
  FaultScript slip;
  slip.skip_at = {{10, 1}};
  StereoConfig by_order;
  by_order.tolerance_seconds = -1;
  auto src = make_stereo_source("stereo:test", std::make_unique<PatternSource>(30, false),
                                std::make_unique<FaultSource>(std::make_unique<PatternSource>(30, false), slip),
                                by_order);
  RecordingApp app;
  const auto r = run(*src, app);
  int mispaired = 0;
  for (const auto& s : app.seen) mispaired += s.picture != s.right;
  EXPECT_EQ(mispaired, 19);
  EXPECT_EQ(r.stats.source_warnings, 0);
}

TEST(StereoFaults, AStepInOneViewsClockBecomesTheNewNormal) {
  // The right view's clock jumps 10 s (a reopened camera): no frame matches within
  // max_skip, so the pair carries on at the new offset after one warning.
  class Jump : public PatternSource {
   public:
    Jump() : PatternSource(40, false) {}
    bool read(Frame& f) override {
      if (!PatternSource::read(f)) return false;
      if (f.index >= 20) f.timestamp += 10;
      return true;
    }
  };
  StereoConfig cfg;
  cfg.max_skip = 4;
  auto src = make_stereo_source("stereo:test", std::make_unique<PatternSource>(40, false), std::make_unique<Jump>(), cfg);
  RecordingApp app;
  const auto r = run(*src, app);
  EXPECT_TRUE(r.stats.error.empty()) << r.stats.error;
  EXPECT_EQ(r.count("stereo_drift"), 1);
  ASSERT_EQ(r.warnings("stereo_drift").size(), 1u);
  EXPECT_NE(r.warnings("stereo_drift")[0].data.at("message").get<std::string>().find("new normal"), std::string::npos);
  EXPECT_EQ(app.seen.size(), 36u);  // four left frames dropped looking for a match
}

TEST(StereoFaults, AStereoPairOfCamerasSurvivesOneSideUnplugged) {
  FakeClock clock;
  auto left = std::make_shared<FakeCamera>(), right = std::make_shared<FakeCamera>();
  left->clock = right->clock = &clock;
  left->frames = right->frames = 30;
  right->unplug_at = {12};
  right->absent_opens = 0;  // back at the first attempt
  auto src = make_stereo_source(
      "stereo:camera:6,camera:7",
      std::make_unique<ResilientSource>("camera:6", fake_camera_opener(left), ResilienceConfig{}, clock.clock()),
      std::make_unique<ResilientSource>("camera:7", fake_camera_opener(right), ResilienceConfig{}, clock.clock()));
  RecordingApp app;
  const auto r = run(*src, app);
  EXPECT_TRUE(r.stats.error.empty()) << r.stats.error;
  EXPECT_EQ(r.count("camera_lost"), 1);
  EXPECT_EQ(r.count("camera_back"), 1);
  const auto lost = r.warnings("camera_lost");
  ASSERT_EQ(lost.size(), 1u);
  EXPECT_EQ(lost[0].data.at("message").get<std::string>().rfind("right view: camera:7", 0), 0u)
      << lost[0].data.at("message");
  // The right view's outage (0.5 s) put it behind: the pair resynchronised and stays paired.
  EXPECT_GE(r.count("stereo_drift"), 1);
  EXPECT_GT(app.seen.size(), 10u);
}
