// The desk end to end, as a user runs it: `handsight calibrate screen` on sim:desk?circles=1, then
// `handsight run desk --calibration screen.yml` on a tap and a drag (sim:desk targets/drags):
// touches stream over --events tcp:PORT; TUIO bundles (--tuio) are decoded by liblo's server side
// and checked for alive/set/fseq semantics; under Xvfb `--mouse x11` moves and presses the real
// pointer (XQueryPointer and the root window's button events).
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "../output/tuio_receiver.hpp"
#include "../output/xvfb.hpp"
#include "local_socket.hpp"
#include "run_cli.hpp"

// Last: Xlib's macros (None, Status, Success, True, ...) break other headers.
#include <X11/Xlib.h>

using namespace handsight::testing;
namespace fs = std::filesystem;

namespace {

// A tap at (300, 300), then a drag from there to (700, 450), on the plain screen; 200 frames.
const char* kSource = "sim:desk?targets=300,300;700,450&hold_frames=15&drags=1&content=plain&frames=200";
constexpr double kTapX = 300, kTapY = 300, kDropX = 700, kDropY = 450, kW = 1024, kH = 768;

fs::path dir() {
  static const fs::path d = [] {
    fs::path p = fs::temp_directory_path() / ("handsight_desk_e2e_" + std::to_string(::getpid()));
    fs::create_directories(p);
    return p;
  }();
  return d;
}

/// screen.yml made the user's way, once per test binary.
const std::string& screen_file() {
  static const std::string path = [] {
    const std::string p = (dir() / "screen.yml").string();
    const auto r = run_cli("calibrate screen --source 'sim:desk?circles=1&frames=100' --out " + p);
    EXPECT_EQ(r.code, 0) << r.out;
    return p;
  }();
  return path;
}

std::vector<nlohmann::json> json_lines(const std::string& text) {
  std::vector<nlohmann::json> out;
  size_t a = 0;
  while (a < text.size()) {
    size_t b = text.find('\n', a);
    if (b == std::string::npos) b = text.size();
    if (b > a && text[a] == '{') out.push_back(nlohmann::json::parse(text.substr(a, b - a)));
    a = b + 1;
  }
  return out;
}

double dist(double x, double y, double tx, double ty) { return std::hypot(x - tx, y - ty); }

}  // namespace

TEST(DeskEndToEnd, TouchesStreamOverTcpAndTuioBundlesFollowTheTapAndTheDrag) {
  ASSERT_FALSE(screen_file().empty());
  TuioReceiver rx;
  ASSERT_TRUE(rx.ok());
  const int port = free_port();
  const std::string cmd = std::string("run desk --source '") + kSource + "' --calibration " + screen_file() +
                          " --events tcp:" + std::to_string(port) + " --tuio " + rx.host_port() + " -q";
  CliResult result;
  std::thread runner([&] { result = run_cli(cmd); });
  const int s = connect_local(port);
  std::string all;
  if (s >= 0) {
    char buf[65536];
    ssize_t got;
    while ((got = ::recv(s, buf, sizeof buf, 0)) > 0) all.append(buf, static_cast<size_t>(got));
    ::close(s);
  }
  runner.join();
  ASSERT_EQ(result.code, 0) << result.out;
  ASSERT_GE(s, 0) << "could not connect to the desk app on port " << port;

  // The JSON events over TCP: one tap and one drag, in that order.
  std::vector<nlohmann::json> downs, moves, ups;
  for (const auto& e : json_lines(all)) {
    const std::string type = e.value("type", "");
    if (type == "touch_down") downs.push_back(e);
    if (type == "touch_move") moves.push_back(e);
    if (type == "touch_up") ups.push_back(e);
  }
  ASSERT_EQ(downs.size(), 2u) << all.substr(0, 4000);
  ASSERT_EQ(ups.size(), 2u);
  EXPECT_NE(downs[0]["id"], downs[1]["id"]);
  EXPECT_LT(dist(downs[0]["screen"][0], downs[0]["screen"][1], kTapX, kTapY), 20) << downs[0].dump();
  EXPECT_LT(dist(downs[1]["screen"][0], downs[1]["screen"][1], kTapX, kTapY), 25) << downs[1].dump();
  EXPECT_LT(dist(ups[1]["screen"][0], ups[1]["screen"][1], kDropX, kDropY), 25) << ups[1].dump();
  int drag_moves = 0;
  for (const auto& m : moves) drag_moves += m["id"] == downs[1]["id"];
  EXPECT_GE(drag_moves, 10);

  // The TUIO bundles.
  std::vector<TuioBundle> bundles;
  while (auto b = rx.next(300)) bundles.push_back(*b);
  ASSERT_GE(bundles.size(), 20u);
  int32_t last_fseq = 0;
  std::vector<int32_t> sessions;                 // in order of appearance
  std::map<int32_t, std::vector<TuioSet>> path;  // per session, its set messages
  std::set<int32_t> gone;
  std::set<int32_t> previous;
  for (const auto& b : bundles) {
    EXPECT_TRUE(b.is_bundle);
    EXPECT_TRUE(b.other_paths.empty());
    ASSERT_GE(b.order.size(), 3u);
    EXPECT_EQ(b.order.front(), "source");
    EXPECT_EQ(b.order[1], "alive");
    EXPECT_EQ(b.order.back(), "fseq");
    EXPECT_GT(b.fseq, last_fseq) << "fseq must increase";
    last_fseq = b.fseq;
    EXPECT_TRUE(std::is_sorted(b.alive.begin(), b.alive.end()));
    EXPECT_EQ(b.sets.size(), b.alive.size()) << "a full update: one set per alive session";
    const std::set<int32_t> now(b.alive.begin(), b.alive.end());
    for (const auto& st : b.sets) {
      EXPECT_TRUE(now.count(st.session)) << "set for a session not alive";
      EXPECT_GE(st.x, 0.f);
      EXPECT_LE(st.x, 1.f);
      path[st.session].push_back(st);
    }
    for (int32_t p : previous)
      if (!now.count(p)) gone.insert(p);
    for (int32_t id : now) {
      EXPECT_FALSE(gone.count(id)) << "session " << id << " came back after it ended";
      if (std::find(sessions.begin(), sessions.end(), id) == sessions.end()) sessions.push_back(id);
    }
    previous = now;
  }
  ASSERT_EQ(sessions.size(), 2u) << "a tap and a drag";
  EXPECT_TRUE(bundles.back().alive.empty()) << "the last bundle ends every touch";
  for (const auto& st : path[sessions[0]])  // the tap stays where it pressed
    EXPECT_LT(dist(st.x * kW, st.y * kH, kTapX, kTapY), 20);
  const auto& drag = path[sessions[1]];
  ASSERT_GE(drag.size(), 20u);
  EXPECT_LT(dist(drag.front().x * kW, drag.front().y * kH, kTapX, kTapY), 25);
  EXPECT_LT(dist(drag.back().x * kW, drag.back().y * kH, kDropX, kDropY), 25);
  // It moves towards the drop point: x grows by 400 px overall, with a positive velocity midway.
  EXPECT_GT(drag.back().x - drag.front().x, 350 / kW);
  EXPECT_GT(drag[drag.size() / 3].vx, 0.f);
}

TEST(DeskEndToEnd, MouseX11MovesAndPressesTheRealPointer) {
  if (!have_xvfb()) GTEST_SKIP() << "Xvfb is not installed (Debian package xvfb, in scripts/packages.txt)";
  ASSERT_FALSE(screen_file().empty());
  Xvfb x;
  ASSERT_TRUE(x.running()) << "Xvfb did not start";
  Display* d = open_button_watcher(x);
  ASSERT_NE(d, nullptr);
  const std::string events = (dir() / "mouse_events.jsonl").string();
  const auto r = run_cli(std::string("run desk --source '") + kSource + "' --calibration " + screen_file() +
                         " --mouse x11:" + x.display() + " --events file:" + events + " -q");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("handsight: mouse -> x11 " + x.display()), std::string::npos) << r.out;

  XSync(d, False);
  std::vector<std::pair<bool, cv::Point>> buttons;  // (press?, where)
  XEvent ev;
  while (XCheckMaskEvent(d, ButtonPressMask | ButtonReleaseMask, &ev)) {
    EXPECT_EQ(ev.xbutton.button, 1u);
    buttons.emplace_back(ev.type == ButtonPress, cv::Point(ev.xbutton.x_root, ev.xbutton.y_root));
  }
  ASSERT_EQ(buttons.size(), 4u) << "press + release for the tap and for the drag";
  EXPECT_TRUE(buttons[0].first && !buttons[1].first && buttons[2].first && !buttons[3].first);
  EXPECT_LT(dist(buttons[0].second.x, buttons[0].second.y, kTapX, kTapY), 20);
  EXPECT_LT(dist(buttons[2].second.x, buttons[2].second.y, kTapX, kTapY), 25);
  EXPECT_LT(dist(buttons[3].second.x, buttons[3].second.y, kDropX, kDropY), 25) << "released where it was dropped";
  // The presses are where the app said its touches went down (the screen is the display's size).
  std::ifstream in(events);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<cv::Point2d> down_at;
  cv::Point2d last_hover(-1, -1);
  for (const auto& e : json_lines(text)) {
    if (e.value("type", "") == "touch_down") down_at.emplace_back(e["screen"][0], e["screen"][1]);
    if (e.value("type", "") == "fingertip") last_hover = {e["screen"][0], e["screen"][1]};
  }
  ASSERT_EQ(down_at.size(), 2u);
  EXPECT_LE(std::abs(buttons[0].second.x - down_at[0].x), 1.0);
  EXPECT_LE(std::abs(buttons[0].second.y - down_at[0].y), 1.0);
  // Afterwards the pointer is where the hovering fingertip last was (the app's last fingertip
  // event), no button held.
  Window root_ret, child;
  int rx = 0, ry = 0, wx = 0, wy = 0;
  unsigned mask = 0;
  XQueryPointer(d, DefaultRootWindow(d), &root_ret, &child, &rx, &ry, &wx, &wy, &mask);
  EXPECT_EQ(mask & Button1Mask, 0u);
  EXPECT_LE(std::abs(rx - last_hover.x), 1.0) << rx << "," << ry;
  EXPECT_LE(std::abs(ry - last_hover.y), 1.0) << rx << "," << ry;
  XCloseDisplay(d);
}
