// The board app through the runner: IR switch commands on the control channel become clicks and
// a held left switch a press, drag and release; malformed commands are refused with a reason;
// the stereo mode refuses a corner file without the picture's plane.
#include <gtest/gtest.h>

#include <mutex>

#include "handsight/apps/board/board.hpp"
#include "handsight/apps/registry.hpp"
#include "handsight/apps/runner.hpp"
#include "handsight/core/error.hpp"
#include "handsight/io/sources.hpp"
#include "temp_dir.hpp"

using namespace handsight;

namespace {

struct Collect final : EventSink {
  std::shared_ptr<std::vector<Event>> events = std::make_shared<std::vector<Event>>();
  void write(const FrameEvents& f) override { events->insert(events->end(), f.events.begin(), f.events.end()); }
  std::string describe() const override { return "collect"; }
};

std::string corners_for(const std::string& source, const std::string& name) {
  auto src = open_source(source + "&frames=1");
  Frame f;
  EXPECT_TRUE(src->read(f));
  std::vector<cv::Point2d> img;
  for (const auto& q : f.truth["corners"]) img.emplace_back(q[0].get<double>(), q[1].get<double>());
  const auto c = geometry::CornerCalibration::solve(f.color.size(), {1024, 768}, img,
                                                    geometry::CornerCalibration::screen_corners({1024, 768}));
  const std::string p = (handsight::testing::temp_dir("board_app") / name).string();
  // The rig copied in (as calibrate corners does), but no plane.
  const bool stereo = !f.right.empty();
  const SourceCalibration cal = src->info().calibration;
  c.save(p, [&](cv::FileStorage& fs) {
    if (stereo) StereoRig::read(cal, "sim").write(fs);
  });
  return p;
}

}  // namespace

/// The board in IR mode on sim:board?variant=ir, its switches from the control channel only.
std::unique_ptr<AppRunner> ir_board(int frames) {
  const std::string src = "sim:board?variant=ir";
  const std::string corners = corners_for(src, "ir_corners.yml");
  Config cfg;
  cfg.set_override("mode", "ir");
  cfg.set_override("switches", "none");
  return std::make_unique<AppRunner>(*find_app("board"),
                                     RunSetup{src + "&frames=" + std::to_string(frames), cfg, corners});
}

TEST(BoardApp, IrSwitchCommandsOnTheControlChannelClickPressAndRelease) {
  const auto board = ir_board(12);
  AppRunner& runner = *board;
  auto sink = std::make_unique<Collect>();
  auto events = sink->events;
  runner.add_sink(std::move(sink));
  ControlChannel& ctl = runner.control();
  EXPECT_NE(ctl.handle(R"({"switch":"right","state":"click"})").find("\"ok\":true"), std::string::npos);
  EXPECT_NE(ctl.handle(R"({"switch":"left","state":"down"})").find("\"ok\":true"), std::string::npos);
  const std::string bad = ctl.handle(R"({"switch":"middle"})");
  EXPECT_NE(bad.find("\"ok\":false"), std::string::npos) << bad;
  EXPECT_NE(ctl.handle(R"({"switch":"left","state":"sideways"})").find("state"), std::string::npos);
  PipelineOptions po;
  po.progress = false;
  runner.run(po);
  int right_clicks = 0, downs = 0, moves = 0, ups = 0;
  for (const auto& e : *events) {
    right_clicks += e.type == EventType::Click && e.label == "right";
    downs += e.type == EventType::TouchDown, moves += e.type == EventType::TouchMove, ups += e.type == EventType::TouchUp;
  }
  // The left switch was pressed before the run: the click of a held left button is skipped
  // (the pointer ignores clicks while a touch drives); the held switch drags and the run's end
  // releases it.
  EXPECT_EQ(downs, 1);
  EXPECT_GE(moves, 5);
  EXPECT_EQ(ups, 1) << "finish() releases the held switch";
  EXPECT_EQ(right_clicks, 0) << "no right click while the left switch holds the pointer";
}

TEST(BoardApp, RightClickCommandGivesOneClickAtTheLed) {
  const std::string src = "sim:board?variant=ir";
  const std::string corners = corners_for(src, "ir_corners2.yml");
  Config cfg;
  cfg.set_override("mode", "ir");
  cfg.set_override("switches", "none");
  AppRunner runner(*find_app("board"), {src + "&frames=6", cfg, corners});
  auto sink = std::make_unique<Collect>();
  auto events = sink->events;
  runner.add_sink(std::move(sink));
  runner.control().handle(R"({"switch":"right","state":"click"})");
  PipelineOptions po;
  po.progress = false;
  runner.run(po);
  int clicks = 0;
  for (const auto& e : *events)
    if (e.type == EventType::Click) {
      ++clicks;
      EXPECT_EQ(e.label, "right");
      ASSERT_TRUE(e.screen.has_value());
      EXPECT_GE(e.screen->x, 0);
      EXPECT_LE(e.screen->x, 1024);
    }
  EXPECT_EQ(clicks, 1);
}

TEST(BoardApp, StereoRefusesCornersWithoutThePlane) {
  const std::string src = "sim:board?variant=stereo";
  const std::string corners = corners_for(src, "st_corners.yml");
  Config cfg;
  cfg.set_override("mode", "stereo");
  try {
    AppRunner runner(*find_app("board"), {src + "&frames=2", cfg, corners});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("plane"), std::string::npos) << e.what();
  }
}

TEST(BoardApp, SwitchCommandsFasterThanFramesAreRefusedNotQueuedForever) {
  const auto board = ir_board(2);
  ControlChannel& ctl = board->control();
  int ok = 0;
  std::string last;
  for (int i = 0; i < 1000; ++i) {
    last = ctl.handle(R"({"switch":"right","state":"click"})");
    ok += last.find("\"ok\":true") != std::string::npos;
  }
  EXPECT_EQ(ok, 256);  // the bound; then each gets an error reply saying why
  EXPECT_NE(last.find("wait for the next frame"), std::string::npos) << last;
}
