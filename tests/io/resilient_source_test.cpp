// Cameras that fail (issue 17): lost and back with back-off, stalls, size changes — each
// injected on a fake clock and run through the real pipeline.
#include <gtest/gtest.h>

#include "fault_run.hpp"
#include "handsight/core/error.hpp"
#include "handsight/io/resilient_source.hpp"
#include "handsight/io/sources.hpp"

using namespace handsight;
using namespace handsight::testing;

TEST(ResilientSource, ACameraUnpluggedAndBackIsReopenedWithGrowingBackOff) {
  FakeClock clock;
  auto cam = std::make_shared<FakeCamera>();
  cam->clock = &clock;
  cam->unplug_at = {10};
  cam->absent_opens = 4;  // four attempts fail, the fifth finds it
  cam->frames = 40;
  ResilientSource src("camera:7", fake_camera_opener(cam), ResilienceConfig{}, clock.clock());
  RecordingApp app;
  const auto r = run(src, app);
  EXPECT_TRUE(r.stats.error.empty()) << r.stats.error;
  // Back-off: the first open at 0; after the loss, attempts 0.5 s later, then 1, 2, 4, 8 s apart.
  ASSERT_EQ(cam->open_times.size(), 6u);
  EXPECT_NEAR(cam->open_times[1], 10 / 30.0 + 0.5, 1e-9);  // the loss came after 10 frames
  const double want[] = {1, 2, 4, 8};
  for (size_t i = 0; i < 4; ++i) EXPECT_NEAR(cam->open_times[i + 2] - cam->open_times[i + 1], want[i], 1e-9) << i;
  EXPECT_EQ(src.reconnects(), 1);
  // Reported: one lost, one back, as events and counts.
  EXPECT_EQ(r.count("camera_lost"), 1);
  EXPECT_EQ(r.count("camera_back"), 1);
  ASSERT_EQ(r.warnings("camera_lost").size(), 1u);
  ASSERT_EQ(r.warnings("camera_back").size(), 1u);
  const auto msg = r.warnings("camera_lost")[0].data.at("message").get<std::string>();
  EXPECT_NE(msg.find("camera:7"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unplugged"), std::string::npos) << msg;
  EXPECT_NE(r.warnings("camera_back")[0].data.at("message").get<std::string>().find("5 reopen attempts"),
            std::string::npos);
  // Every frame the camera showed was processed, numbered without a break, time increasing
  // and carrying the outage (15.5 s) instead of restarting at 0.
  ASSERT_EQ(app.seen.size(), 40u);
  for (size_t i = 0; i < app.seen.size(); ++i) {
    EXPECT_EQ(app.seen[i].index, static_cast<int64_t>(i));
    EXPECT_EQ(app.seen[i].picture, static_cast<int64_t>(i));
    if (i > 0) {
      EXPECT_GT(app.seen[i].t, app.seen[i - 1].t);
    }
  }
  EXPECT_GT(app.seen[10].t - app.seen[9].t, 15.0);
}

TEST(ResilientSource, ADeviceThatOpensButFailsAtOnceIsOneOutageWithGrowingBackOff) {
  FakeClock clock;
  auto cam = std::make_shared<FakeCamera>();
  cam->clock = &clock;
  cam->unplug_at = {10};
  cam->absent_opens = 1;  // not there at the first attempt,
  cam->dead_opens = 2;    // then opened twice but dead at the first read, then back
  cam->frames = 20;
  ResilientSource src("camera:7", fake_camera_opener(cam), {}, clock.clock());
  RecordingApp app;
  const auto r = run(src, app);
  EXPECT_TRUE(r.stats.error.empty()) << r.stats.error;
  ASSERT_EQ(cam->open_times.size(), 5u);
  const double want[] = {1, 2, 4};  // still growing: the dead opens did not reset it
  for (size_t i = 0; i < 3; ++i) EXPECT_NEAR(cam->open_times[i + 2] - cam->open_times[i + 1], want[i], 1e-9) << i;
  EXPECT_EQ(r.count("camera_lost"), 1);
  EXPECT_EQ(r.count("camera_back"), 1);
  ASSERT_EQ(r.warnings("camera_back").size(), 1u);
  EXPECT_NE(r.warnings("camera_back")[0].data.at("message").get<std::string>().find("4 reopen attempts"),
            std::string::npos)
      << r.warnings("camera_back")[0].data.at("message");
  EXPECT_EQ(app.seen.size(), 20u);
}

TEST(ResilientSource, TheBackOffStopsGrowingAtItsMaximum) {
  FakeClock clock;
  auto cam = std::make_shared<FakeCamera>();
  cam->clock = &clock;
  cam->unplug_at = {3};
  cam->absent_opens = 8;
  cam->frames = 6;
  ResilienceConfig cfg;
  cfg.initial_backoff_seconds = 1;
  cfg.backoff_factor = 3;
  cfg.max_backoff_seconds = 5;
  ResilientSource src("camera:7", fake_camera_opener(cam), cfg, clock.clock());
  RecordingApp app;
  const auto r = run(src, app);
  EXPECT_TRUE(r.stats.error.empty()) << r.stats.error;
  ASSERT_EQ(cam->open_times.size(), 10u);
  EXPECT_NEAR(cam->open_times[1], 3 / 30.0 + 1, 1e-9);
  const double want[] = {3, 5, 5, 5, 5, 5, 5, 5};
  for (size_t i = 0; i < 8; ++i) EXPECT_NEAR(cam->open_times[i + 2] - cam->open_times[i + 1], want[i], 1e-9) << i;
  EXPECT_EQ(app.seen.size(), 6u);
}

TEST(ResilientSource, ACameraThatNeverReturnsFailsTheRunAfterMaxAttemptsNamingIt) {
  FakeClock clock;
  auto cam = std::make_shared<FakeCamera>();
  cam->clock = &clock;
  cam->unplug_at = {5};
  cam->absent_opens = -1;
  ResilienceConfig cfg;
  cfg.max_attempts = 3;
  ResilientSource src("camera:7", fake_camera_opener(cam), cfg, clock.clock());
  RecordingApp app;
  const auto r = run(src, app);
  EXPECT_NE(r.stats.error.find("camera:7"), std::string::npos) << r.stats.error;
  EXPECT_NE(r.stats.error.find("not back after 3 reopen attempts"), std::string::npos) << r.stats.error;
  EXPECT_NE(r.stats.error.find("does not exist"), std::string::npos) << r.stats.error;  // the last reason
  EXPECT_LE(app.seen.size(), 5u);  // a failed run may leave queued frames unprocessed
  EXPECT_EQ(r.count("camera_lost"), 1);  // counted though the run failed
  EXPECT_EQ(cam->open_times.size(), 4u);
}

TEST(ResilientSource, ACancelledRunEndsWhileTheCameraIsAway) {
  FakeClock clock;
  auto cam = std::make_shared<FakeCamera>();
  cam->clock = &clock;
  cam->unplug_at = {5};
  cam->absent_opens = -1;  // for ever, with max_attempts -1: only the cancel ends it
  std::atomic<bool> cancel{false};
  ResilienceClock c = clock.clock();
  const auto sleep = c.sleep;
  c.sleep = [&, sleep](double s) {
    sleep(s);
    if (clock.t > 3600) cancel = true;  // an hour of fake time away, then the user gives up
  };
  ResilientSource src("camera:7", fake_camera_opener(cam), {}, c);
  RecordingApp app;
  const auto r = run(src, app, &cancel);
  EXPECT_TRUE(r.stats.error.empty()) << r.stats.error;
  EXPECT_EQ(app.seen.size(), 5u);
  EXPECT_GT(cam->open_times.size(), 300u);  // 10 s apart for most of the hour
  EXPECT_LT(cam->open_times.size(), 400u);
  EXPECT_EQ(r.count("camera_lost"), 1);  // one outage, one warning, however many attempts
  EXPECT_EQ(r.count("camera_back"), 0);
}

TEST(ResilientSource, AStallIsWarnedAndTheFramesGoOn) {
  FakeClock clock;
  auto cam = std::make_shared<FakeCamera>();
  cam->clock = &clock;
  cam->frames = 30;
  cam->stall_before = {{12, 5.0}, {20, 1.0}};  // 5 s without a frame; 1 s is under stall=2
  ResilientSource src("camera:7", fake_camera_opener(cam), {}, clock.clock());
  RecordingApp app;
  const auto r = run(src, app);
  EXPECT_TRUE(r.stats.error.empty()) << r.stats.error;
  EXPECT_EQ(app.seen.size(), 30u);
  ASSERT_EQ(r.count("stalled"), 1);
  const auto w = r.warnings("stalled");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].frame, 12);
  EXPECT_NE(w[0].data.at("message").get<std::string>().find("no frame for 5.0 s"), std::string::npos)
      << w[0].data.at("message");
  EXPECT_EQ(r.count("camera_lost"), 0);
}

TEST(ResilientSource, FramesOfAnotherSizeAreWarnedOnceAndResizedBack) {
  FakeClock clock;
  auto cam = std::make_shared<FakeCamera>();
  cam->clock = &clock;
  cam->size_from = {{10, {64, 48}}, {20, {32, 24}}, {25, {40, 30}}};
  cam->frames = 30;
  ResilientSource src("camera:7", fake_camera_opener(cam), {}, clock.clock());
  RecordingApp app;
  const auto r = run(src, app);
  EXPECT_TRUE(r.stats.error.empty()) << r.stats.error;
  ASSERT_EQ(app.seen.size(), 30u);
  for (const auto& s : app.seen) {
    EXPECT_EQ(s.size, cv::Size(32, 24)) << s.index;  // the stages never see a size change
    EXPECT_EQ(s.picture, s.index);
  }
  EXPECT_EQ(r.count("frame_size_changed"), 2);  // at 10 and at 25, not once per frame
  const auto w = r.warnings("frame_size_changed");
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0].frame, 10);
  EXPECT_NE(w[0].data.at("message").get<std::string>().find("64x48 now, 32x24 at the start"), std::string::npos);
}

TEST(ResilientSource, SizeChangesMayBeDroppedOrFailTheRun) {
  for (const auto policy : {ResilienceConfig::OnSizeChange::Drop, ResilienceConfig::OnSizeChange::Fail}) {
    FakeClock clock;
    auto cam = std::make_shared<FakeCamera>();
    cam->clock = &clock;
    cam->size_from = {{10, {64, 48}}, {15, {32, 24}}};
    cam->frames = 20;
    ResilienceConfig cfg;
    cfg.on_size_change = policy;
    ResilientSource src("camera:7", fake_camera_opener(cam), cfg, clock.clock());
    RecordingApp app;
    const auto r = run(src, app);
    if (policy == ResilienceConfig::OnSizeChange::Drop) {
      EXPECT_TRUE(r.stats.error.empty()) << r.stats.error;
      ASSERT_EQ(app.seen.size(), 15u);  // 10-14 dropped
      EXPECT_EQ(app.seen[10].picture, 15);
      EXPECT_EQ(app.seen[10].index, 10);  // numbered without a break
      EXPECT_EQ(r.count("frame_size_changed"), 1);
    } else {
      EXPECT_NE(r.stats.error.find("64x48 now"), std::string::npos) << r.stats.error;
      EXPECT_LE(app.seen.size(), 10u);
    }
  }
}

TEST(ResilientSource, OptionsAreReadAndCheckedFromTheSourceString) {
  const auto c = ResilienceConfig::from_spec(SourceSpec::parse(
      "camera:0?reconnect_initial=0.25&reconnect_factor=3&reconnect_max=4&reconnect_attempts=7&stall=1.5&on_resize=drop"));
  EXPECT_DOUBLE_EQ(c.initial_backoff_seconds, 0.25);
  EXPECT_DOUBLE_EQ(c.backoff_factor, 3);
  EXPECT_DOUBLE_EQ(c.max_backoff_seconds, 4);
  EXPECT_EQ(c.max_attempts, 7);
  EXPECT_DOUBLE_EQ(c.stall_seconds, 1.5);
  EXPECT_EQ(c.on_size_change, ResilienceConfig::OnSizeChange::Drop);
  for (const char* bad : {"reconnect_initial=0", "reconnect_factor=0.5", "reconnect_max=0.1", "reconnect_attempts=0",
                          "reconnect_attempts=2.5", "stall=-1", "on_resize=stretch"}) {
    try {
      ResilienceConfig::from_spec(SourceSpec::parse(std::string("camera:0?") + bad));
      ADD_FAILURE() << bad << " was accepted";
    } catch (const InputError& e) {
      const std::string key = std::string(bad).substr(0, std::string(bad).find('='));
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
  // Through open_source: a bad option, or resilient= neither 0 nor 1, before any device.
  EXPECT_THROW(open_source("camera:42?resilient=2"), InputError);
  EXPECT_THROW(open_source("camera:42?stall=soon"), InputError);
  // Opting out or not, a camera that is not there at the start is an error at once.
  EXPECT_THROW(open_source("camera:42?resilient=0"), SourceError);
  EXPECT_THROW(open_source("camera:42"), SourceError);
}

