// Cancelling the screen and corner calibrations: the run stops before its next frame with
// Cancelled and writes nothing; from the Screen page (over the WebSocket) the cancel is answered
// while the calibration still runs, and the calibration's reply says "cancelled"; a run after a
// cancelled one completes and writes its file.
#include <atomic>
#include <fstream>
#include <utility>  // before Asio: its awaitable.hpp uses std::exchange without including it

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "handsight/core/error.hpp"
#include "handsight/eval/calibrate.hpp"
#include "handsight/studio/studio.hpp"
#include "temp_dir.hpp"

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace fs = std::filesystem;
using tcp = asio::ip::tcp;
using namespace handsight;
using nlohmann::json;

TEST(CalibrationCancel, ScreenRunStopsAtTheNextFrameAndWritesNothing) {
  const fs::path out = handsight::testing::temp_dir("cancel_screen") / "screen.yml";
  fs::remove(out);
  std::atomic<bool> cancel{false};
  int last_slot = -1;
  ScreenRunOptions o;
  o.source = "sim:desk?circles=1";
  o.cancel = &cancel;
  o.on_slot = [&](int slot, int) {
    last_slot = slot;
    if (slot == 1) cancel = true;  // after the background and the first circle
  };
  try {
    run_screen_calibration(o, out.string());
    FAIL() << "the cancelled run finished";
  } catch (const Cancelled& e) {
    EXPECT_NE(std::string(e.what()).find("cancelled after 20 of 100 frames"), std::string::npos) << e.what();
  }
  EXPECT_EQ(last_slot, 1) << "frames were read after the cancel";
  EXPECT_FALSE(fs::exists(out));
}

TEST(CalibrationCancel, CornerRunStopsAndWritesNothing) {
  const fs::path out = handsight::testing::temp_dir("cancel_corners") / "corners.yml";
  fs::remove(out);
  std::atomic<bool> cancel{false};
  int marked = 0;
  CornersRunOptions o;
  o.source = "sim:board";
  o.cancel = &cancel;
  o.progress = [&](const CornerProgress& p) {
    marked += p.marked;
    if (p.corner == 1 && p.marked) cancel = true;
    return true;
  };
  EXPECT_THROW(run_corner_calibration(o, out.string()), Cancelled);
  EXPECT_EQ(marked, 2);
  EXPECT_FALSE(fs::exists(out));
  // The same run uncancelled writes its file.
  cancel = false;
  o.progress = nullptr;
  run_corner_calibration(o, out.string());
  EXPECT_TRUE(fs::exists(out));
}

namespace {
struct WsClient {
  asio::io_context ioc;
  websocket::stream<tcp::socket> ws{ioc};
  explicit WsClient(uint16_t port) {
    ws.next_layer().connect({asio::ip::make_address("127.0.0.1"), port});
    ws.handshake("127.0.0.1:" + std::to_string(port), "/ws");
  }
  void send(const json& j) {
    ws.text(true);
    ws.write(asio::buffer(j.dump()));
  }
  /// The next JSON text message (frames skipped).
  json next() {
    for (;;) {
      beast::flat_buffer b;
      ws.read(b);
      if (ws.got_text()) return json::parse(beast::buffers_to_string(b.data()));
    }
  }
};
}  // namespace

TEST(CalibrationCancel, TheScreenPagesCancelIsAnsweredWhileTheRunGoesOnAndStopsIt) {
  const fs::path root = handsight::testing::temp_dir("cancel_studio");
  fs::remove_all(root);
  fs::create_directories(root / "web");
  std::ofstream(root / "web" / "index.html") << "<html></html>";
  studio::StudioOptions so;
  so.server.port = 0;
  so.server.web_root = root / "web";
  so.run.app = "view";
  so.run.source = "sim:testpattern?frames=-1&width=160&height=120";
  so.out_dir = root / "out";
  studio::Studio s(std::move(so));

  // Nothing to cancel: a clear error.
  const json none = s.execute(R"({"cmd":"cancel_calibration"})");
  EXPECT_FALSE(none["ok"].get<bool>());
  EXPECT_EQ(none["error"], "no calibration is running");

  WsClient c(s.port());
  // 60 frames per circle: the run is long enough to be cancelled in the middle.
  c.send({{"cmd", "calibrate_screen"}, {"id", 1}, {"source", "sim:desk?circles=1&circle_frames=60"}, {"name", "cut"}});
  bool sent_cancel = false, cancel_answered = false;
  json result;
  for (;;) {
    const json m = c.next();
    if (m["type"] == "calibration" && !sent_cancel) {  // the run is under way: cancel it
      c.send({{"cmd", "cancel_calibration"}, {"id", 2}});
      sent_cancel = true;
    }
    if (m["type"] != "reply") continue;
    if (m["id"] == 2) {
      EXPECT_TRUE(m["ok"].get<bool>()) << m.dump();
      EXPECT_EQ(m["cancelling"], "screen");
      EXPECT_TRUE(result.is_null()) << "the cancel was answered only after the calibration";
      cancel_answered = true;
    }
    if (m["id"] == 1) result = m;
    if (cancel_answered && !result.is_null()) break;
  }
  ASSERT_TRUE(result["ok"].get<bool>()) << result.dump();
  EXPECT_EQ(result["status"], "cancelled");
  EXPECT_FALSE(result["written"].get<bool>());
  EXPECT_FALSE(fs::exists(root / "out" / "cut.yml"));

  // The next run is not cancelled by the old request: it completes and writes its file.
  const json done = s.execute(R"({"cmd":"calibrate_screen","source":"sim:desk?circles=1","name":"whole"})");
  ASSERT_TRUE(done["ok"].get<bool>()) << done.dump();
  EXPECT_EQ(done["status"], "done");
  EXPECT_TRUE(fs::exists(root / "out" / "whole.yml"));
  s.stop();
}
