// The TUIO sink as a TUIO client sees it: bundles decoded by liblo's OSC server side from a UDP
// socket on 127.0.0.1. A tap (down at frame 1, up at frame 3) overlapping a drag (down, 5 moves,
// up), then the tap's touch id coming down again: per frame `alive` holds exactly the touches
// that are down, `set` carries screen / screen_size and the velocity, session ids are stable
// through a touch and new for the next one, fseq strictly increases; malformed events are
// skipped; bad HOST:PORT strings are errors naming them.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "handsight/core/error.hpp"
#include "handsight/output/tuio.hpp"
#include "touch_events.hpp"
#include "tuio_receiver.hpp"

using namespace handsight;
using namespace handsight::testing;

namespace {

constexpr float kTol = 1e-5f;

const TuioSet* set_of(const TuioBundle& b, int32_t session) {
  for (const auto& s : b.sets)
    if (s.session == session) return &s;
  return nullptr;
}

/// Every bundle is well formed: a bundle of source, alive, one set per alive session, fseq.
void expect_well_formed(const TuioBundle& b) {
  EXPECT_TRUE(b.is_bundle);
  EXPECT_TRUE(b.other_paths.empty());
  ASSERT_GE(b.order.size(), 3u);
  EXPECT_EQ(b.order.front(), "source");
  EXPECT_EQ(b.source.rfind("handsight@", 0), 0u) << b.source;
  EXPECT_EQ(b.order[1], "alive");
  EXPECT_EQ(b.order.back(), "fseq");
  EXPECT_EQ(b.types.back(), "si");
  EXPECT_EQ(b.sets.size(), b.alive.size());
  EXPECT_EQ(b.order.size(), 3 + b.alive.size());
  EXPECT_TRUE(std::is_sorted(b.alive.begin(), b.alive.end()));
  for (int32_t s : b.alive) EXPECT_NE(set_of(b, s), nullptr) << "no set for alive session " << s;
}

std::string error_of(const std::string& spec) {
  try {
    make_tuio_sink(spec);
  } catch (const InputError& e) {
    return e.what();
  } catch (const SinkError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Tuio, TapAndOverlappingDragKeepAliveSetAndFseqSemantics) {
  TuioReceiver rx;
  ASSERT_TRUE(rx.ok());
  TuioSink sink(parse_tuio_target(rx.host_port()));
  EXPECT_EQ(sink.describe(), "udp://" + rx.host_port());

  // The script: per frame, the events and the touch ids that are down after it.
  const auto drag_at = [](int k) { return cv::Point2d(100 + 50 * k, 200 + 20 * k); };
  std::vector<FrameEvents> frames;
  std::vector<std::vector<int>> down;
  frames.push_back(frame_of(0));
  down.push_back({});
  frames.push_back(frame_of(1, {screen_event(EventType::TouchDown, 1, 7, 512, 384)}));
  down.push_back({7});
  frames.push_back(frame_of(2, {screen_event(EventType::TouchDown, 2, 3, drag_at(0).x, drag_at(0).y)}));
  down.push_back({3, 7});
  frames.push_back(frame_of(3, {screen_event(EventType::TouchUp, 3, 7, 512, 384),
                                screen_event(EventType::TouchMove, 3, 3, drag_at(1).x, drag_at(1).y)}));
  down.push_back({3});
  for (int k = 2; k <= 5; ++k) {
    frames.push_back(frame_of(2 + k, {screen_event(EventType::TouchMove, 2 + k, 3, drag_at(k).x, drag_at(k).y)}));
    down.push_back({3});
  }
  frames.push_back(frame_of(8, {screen_event(EventType::TouchUp, 8, 3, drag_at(5).x, drag_at(5).y)}));
  down.push_back({});
  frames.push_back(frame_of(9));  // nothing alive, nothing changed: skipped (see tuio.hpp)
  down.push_back({});
  frames.push_back(frame_of(10, {screen_event(EventType::TouchDown, 10, 7, 1024, 0)}));  // the tap's id again
  down.push_back({7});

  std::map<int, int32_t> session_of;  // touch id -> session, while down
  std::vector<int32_t> all_sessions;
  int32_t last_fseq = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(frames[i].frame));
    sink.write(frames[i]);
    if (frames[i].frame == 9) {
      EXPECT_FALSE(rx.next(50)) << "a quiet frame after an empty bundle must not be sent";
      continue;
    }
    const auto b = rx.next();
    ASSERT_TRUE(b) << "no bundle for this frame";
    expect_well_formed(*b);
    EXPECT_GT(b->fseq, last_fseq);
    EXPECT_EQ(b->fseq, frames[i].frame + 1);
    last_fseq = b->fseq;
    ASSERT_EQ(b->alive.size(), down[i].size());
    // Sessions: new for a touch that came down this frame, the same as before for one still down.
    for (const Event& e : frames[i].events)
      if (e.type == EventType::TouchUp) session_of.erase(e.id);
    for (int id : down[i]) {
      const auto it = session_of.find(id);
      if (it != session_of.end()) {
        EXPECT_NE(std::find(b->alive.begin(), b->alive.end(), it->second), b->alive.end()) << "touch " << id;
        continue;
      }
      std::vector<int32_t> fresh;
      for (int32_t s : b->alive)
        if (std::find(all_sessions.begin(), all_sessions.end(), s) == all_sessions.end()) fresh.push_back(s);
      ASSERT_EQ(fresh.size(), 1u) << "touch " << id << " must bring exactly one new session";
      if (!all_sessions.empty()) {
        EXPECT_GT(fresh[0], *std::max_element(all_sessions.begin(), all_sessions.end()));
      }
      session_of[id] = fresh[0];
      all_sessions.push_back(fresh[0]);
    }
    // Positions: screen / screen_size of the touch's latest event.
    for (int id : down[i]) {
      const TuioSet* s = set_of(*b, session_of[id]);
      ASSERT_NE(s, nullptr);
      cv::Point2d px = id == 3 ? drag_at(std::clamp(static_cast<int>(frames[i].frame) - 2, 0, 5))
                               : (frames[i].frame >= 10 ? cv::Point2d(1024, 0) : cv::Point2d(512, 384));
      EXPECT_NEAR(s->x, px.x / kScreenW, kTol) << "touch " << id;
      EXPECT_NEAR(s->y, px.y / kScreenH, kTol) << "touch " << id;
    }
  }
  EXPECT_EQ(all_sessions.size(), 3u);  // the tap, the drag, the tap's touch id down again

  // close() with the touch still down: one last bundle whose alive is empty.
  sink.close();
  const auto last = rx.next();
  ASSERT_TRUE(last);
  expect_well_formed(*last);
  EXPECT_TRUE(last->alive.empty());
  EXPECT_GT(last->fseq, last_fseq);
  EXPECT_FALSE(rx.next(50));
}

TEST(Tuio, VelocityAndAccelerationInNormalisedUnitsPerSecond) {
  TuioReceiver rx;
  ASSERT_TRUE(rx.ok());
  TuioSink sink(parse_tuio_target(rx.host_port()));
  sink.write(frame_of(0, {screen_event(EventType::TouchDown, 0, 1, 100, 200)}));
  auto b = rx.next();
  ASSERT_TRUE(b && b->sets.size() == 1);
  EXPECT_EQ(b->sets[0].vx, 0.0f);
  EXPECT_EQ(b->sets[0].accel, 0.0f);
  const double vx = 50.0 / kScreenW * kFps, vy = 20.0 / kScreenH * kFps;
  for (int k = 1; k <= 3; ++k) {
    sink.write(frame_of(k, {screen_event(EventType::TouchMove, k, 1, 100 + 50 * k, 200 + 20 * k)}));
    b = rx.next();
    ASSERT_TRUE(b && b->sets.size() == 1);
    EXPECT_NEAR(b->sets[0].vx, vx, 1e-4);
    EXPECT_NEAR(b->sets[0].vy, vy, 1e-4);
    // From rest to speed |v| in one frame, then steady.
    EXPECT_NEAR(b->sets[0].accel, k == 1 ? std::hypot(vx, vy) * kFps : 0.0, 1e-3) << "move " << k;
  }
  // A frame without an event for the touch: it is still alive and resent unchanged.
  sink.write(frame_of(4));
  b = rx.next();
  ASSERT_TRUE(b && b->sets.size() == 1);
  EXPECT_NEAR(b->sets[0].x, 250.0 / kScreenW, kTol);
  EXPECT_NEAR(b->sets[0].vx, vx, 1e-4);
}

TEST(Tuio, TapWithinOneFrameIsAliveForThatFrameOnly) {
  TuioReceiver rx;
  ASSERT_TRUE(rx.ok());
  TuioSink sink(parse_tuio_target(rx.host_port()));
  sink.write(frame_of(5, {screen_event(EventType::TouchDown, 5, 2, 300, 300),
                          screen_event(EventType::TouchUp, 5, 2, 300, 300)}));
  auto b = rx.next();
  ASSERT_TRUE(b);
  ASSERT_EQ(b->alive.size(), 1u);
  ASSERT_EQ(b->sets.size(), 1u);
  EXPECT_NEAR(b->sets[0].x, 300.0 / kScreenW, kTol);
  sink.write(frame_of(6));
  b = rx.next();
  ASSERT_TRUE(b);
  EXPECT_TRUE(b->alive.empty());
  sink.close();
  EXPECT_FALSE(rx.next(50)) << "nothing was alive at close";
}

TEST(Tuio, MalformedAndOtherEventsAreSkippedNeverFatal) {
  TuioReceiver rx;
  ASSERT_TRUE(rx.ok());
  TuioSink sink(parse_tuio_target(rx.host_port()));
  Event no_screen = screen_event(EventType::TouchDown, 0, 1, 10, 10);
  no_screen.screen.reset();
  Event no_size = screen_event(EventType::TouchDown, 0, 2, 10, 10);
  no_size.data.erase("screen_size");
  Event bad_size = screen_event(EventType::TouchDown, 0, 3, 10, 10);
  bad_size.data["screen_size"] = nlohmann::json::array({0, "wide"});
  Event nan_pos = screen_event(EventType::TouchMove, 0, 4, std::nan(""), 10);
  Event hover = screen_event(EventType::Fingertip, 0, 5, 10, 10);  // pointing: no TUIO cursor
  Event click = screen_event(EventType::Click, 0, 6, 10, 10);
  Event stray_up = screen_event(EventType::TouchUp, 0, 9, 10, 10);  // never down
  sink.write(frame_of(0, {no_screen, no_size, bad_size, nan_pos, hover, click, stray_up}));
  const auto b = rx.next();
  ASSERT_TRUE(b);
  expect_well_formed(*b);
  EXPECT_TRUE(b->alive.empty());
  // Off-screen positions are clamped into [0, 1].
  sink.write(frame_of(1, {screen_event(EventType::TouchDown, 1, 1, -50, 5000)}));
  const auto c = rx.next();
  ASSERT_TRUE(c && c->sets.size() == 1);
  EXPECT_EQ(c->sets[0].x, 0.0f);
  EXPECT_EQ(c->sets[0].y, 1.0f);
}

TEST(Tuio, NobodyListeningIsNotAnError) {
  unsigned short port;
  {
    TuioReceiver rx;  // a port that was free a moment ago and is closed again
    port = rx.port();
  }
  TuioSink sink(parse_tuio_target("127.0.0.1:" + std::to_string(port)));
  for (int f = 0; f < 5; ++f)
    EXPECT_NO_THROW(sink.write(frame_of(f, {screen_event(EventType::TouchDown, f, f, 1, 1)})));
  EXPECT_NO_THROW(sink.close());
  EXPECT_EQ(sink.bundles_sent(), 6);
}

TEST(Tuio, TargetStrings) {
  auto t = parse_tuio_target("");
  EXPECT_EQ(t.host, "127.0.0.1");
  EXPECT_EQ(t.port, 3333);
  t = parse_tuio_target("localhost");
  EXPECT_EQ(t.host, "localhost");
  EXPECT_EQ(t.port, 3333);
  t = parse_tuio_target(":4444");
  EXPECT_EQ(t.host, "127.0.0.1");
  EXPECT_EQ(t.port, 4444);
  t = parse_tuio_target("127.0.0.1:3334");
  EXPECT_EQ(t.port, 3334);
  for (const char* bad : {"nohost:", "host:99999", "host:0", "host:33x", "host:-1"}) {
    const std::string msg = error_of(bad);
    EXPECT_NE(msg.find(std::string("'") + bad + "'"), std::string::npos) << bad << ": " << msg;
  }
  EXPECT_NE(error_of("host:99999").find("1-65535"), std::string::npos);
}
