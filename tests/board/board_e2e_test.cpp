// The board end to end, as a user runs it: `handsight calibrate corners` on sim:board (the
// simulator plays the user), then `handsight run board --mode mono|ir --calibration corners.yml
// --mouse x11:DISPLAY` under Xvfb: the real pointer ends where the app's last cursor event put
// it (XQueryPointer) and every click the app emitted arrives as a button press + release on the
// root window (left = 1, right = 3); the IR glove's left switch presses and releases button 1.
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "../output/xvfb.hpp"
#include "run_cli.hpp"
#include "temp_dir.hpp"

// Last: Xlib's macros (None, Status, Success, True, ...) break other headers.
#include <X11/Xlib.h>

using namespace handsight::testing;

namespace {

std::string dir() { return temp_dir("board_e2e").string(); }

std::vector<nlohmann::json> events_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<nlohmann::json> out;
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] == '{') out.push_back(nlohmann::json::parse(line));
  return out;
}

struct Buttons {
  std::vector<std::pair<bool, unsigned>> seq;  // (press?, button)
};

Buttons drain(Display* d) {
  Buttons b;
  XSync(d, False);
  XEvent ev;
  while (XCheckMaskEvent(d, ButtonPressMask | ButtonReleaseMask, &ev))
    b.seq.emplace_back(ev.type == ButtonPress, ev.xbutton.button);
  return b;
}

cv::Point pointer(Display* d, unsigned* mask) {
  Window root_ret, child;
  int rx = 0, ry = 0, wx = 0, wy = 0;
  XQueryPointer(d, DefaultRootWindow(d), &root_ret, &child, &rx, &ry, &wx, &wy, mask);
  return {rx, ry};
}

}  // namespace

TEST(BoardEndToEnd, CalibrateCornersWritesAHomographyAndRunRefusesWithoutOne) {
  const std::string corners = dir() + "/corners_cli.yml";
  auto r = run_cli("calibrate corners --source 'sim:board?frames=2' --out " + corners);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("residual"), std::string::npos) << r.out;
  std::ifstream in(corners);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("handsight.board_corners"), std::string::npos);
  EXPECT_NE(text.find("camera_matrix"), std::string::npos) << "the camera is copied in";
  r = run_cli("run board --source 'sim:board?frames=2' --events file:/dev/null -q");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("calibrate corners"), std::string::npos) << r.out;
  r = run_cli("run board --source 'sim:board?frames=2' --calibration " + dir() + "/no_such.yml -q");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("no_such.yml"), std::string::npos) << r.out;
}

TEST(BoardEndToEnd, MonoMovesTheRealPointerAndClicks) {
  if (!have_xvfb()) GTEST_SKIP() << "Xvfb is not installed (Debian package xvfb, in scripts/packages.txt)";
  const std::string corners = dir() + "/corners_mono.yml";
  ASSERT_EQ(run_cli("calibrate corners --source 'sim:board?frames=2' --out " + corners).code, 0);
  Xvfb x;
  ASSERT_TRUE(x.running()) << "Xvfb did not start";
  Display* d = open_button_watcher(x);
  ASSERT_NE(d, nullptr);
  const std::string events = dir() + "/mono_events.jsonl";
  // 320 frames: the first left click (segment 1) and the first right click (segment 3).
  const auto r = run_cli("run board --mode mono --source 'sim:board?frames=320' --calibration " + corners +
                         " --mouse x11:" + x.display() + " --events file:" + events + " -q");
  ASSERT_EQ(r.code, 0) << r.out;
  std::vector<unsigned> clicks;
  cv::Point2d last(-1, -1);
  for (const auto& e : events_of(events)) {
    const std::string t = e.value("type", "");
    if (t == "click") clicks.push_back(e.value("label", "") == "right" ? 3u : 1u);
    if (t == "fingertip") last = {e["screen"][0], e["screen"][1]};
  }
  ASSERT_GE(clicks.size(), 1u) << "the simulated hand clicks; the app saw none";
  const Buttons b = drain(d);
  ASSERT_EQ(b.seq.size(), 2 * clicks.size()) << "a press and a release per click";
  for (size_t i = 0; i < clicks.size(); ++i) {
    EXPECT_TRUE(b.seq[2 * i].first && !b.seq[2 * i + 1].first);
    EXPECT_EQ(b.seq[2 * i].second, clicks[i]);
    EXPECT_EQ(b.seq[2 * i + 1].second, clicks[i]);
  }
  unsigned mask = 0;
  const cv::Point p = pointer(d, &mask);
  EXPECT_EQ(mask & (Button1Mask | Button3Mask), 0u) << "no button left held";
  EXPECT_LE(std::abs(p.x - last.x), 1.0) << p;
  EXPECT_LE(std::abs(p.y - last.y), 1.0) << p;
  XCloseDisplay(d);
}

TEST(BoardEndToEnd, IrMovesThePointerAndTheGlovesSwitchPressesAndReleases) {
  if (!have_xvfb()) GTEST_SKIP() << "Xvfb is not installed";
  const std::string corners = dir() + "/corners_ir.yml";
  ASSERT_EQ(run_cli("calibrate corners --mode ir --source 'sim:board?variant=ir&frames=2' --out " + corners).code, 0);
  Xvfb x;
  ASSERT_TRUE(x.running());
  Display* d = open_button_watcher(x);
  ASSERT_NE(d, nullptr);
  const std::string events = dir() + "/ir_events.jsonl";
  const auto r = run_cli("run board --mode ir --switches sim --source 'sim:board?variant=ir&frames=170' --calibration " +
                         corners + " --mouse x11:" + x.display() + " --events file:" + events + " -q");
  ASSERT_EQ(r.code, 0) << r.out;
  int downs = 0, ups = 0;
  cv::Point2d last(-1, -1);
  for (const auto& e : events_of(events)) {
    const std::string t = e.value("type", "");
    downs += t == "touch_down", ups += t == "touch_up";
    if (e.contains("screen") && e["screen"].is_array()) last = {e["screen"][0], e["screen"][1]};
  }
  ASSERT_GE(downs, 1) << "the glove's left switch (the simulator's left click) presses";
  EXPECT_EQ(downs, ups);
  const Buttons b = drain(d);
  ASSERT_EQ(b.seq.size(), static_cast<size_t>(2 * downs));
  EXPECT_TRUE(b.seq[0].first && b.seq[0].second == 1u && !b.seq[1].first);
  unsigned mask = 0;
  const cv::Point p = pointer(d, &mask);
  EXPECT_EQ(mask & Button1Mask, 0u);
  EXPECT_LE(std::abs(p.x - last.x), 1.0) << p;
  EXPECT_LE(std::abs(p.y - last.y), 1.0) << p;
  XCloseDisplay(d);
}

TEST(BoardCli, EvalRefusesAMisspeltOptionKey) {
  // As `run` does, before any work; the eval's own keys (reference_reps, dataset...) pass.
  const auto r = run_cli("eval board -q --frames 2 --set min_are=10");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("unknown option 'min_are'"), std::string::npos) << r.out;
}
