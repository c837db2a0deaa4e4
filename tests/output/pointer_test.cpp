// The pointer sink: its semantics on a recording backend (which touch drives, drags, hover,
// clicks, scaling to the device, malformed events, no stuck button); the X11 backend on a real X
// server (Xvfb) read back with XQueryPointer and ButtonPress/ButtonRelease events on the root
// window; the uinput backend (a device libevdev sees, or a clear error naming /dev/uinput); and
// bad backend strings.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <libevdev/libevdev.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "handsight/core/error.hpp"
#include "handsight/output/pointer.hpp"
#include "touch_events.hpp"
#include "xvfb.hpp"

// Last: Xlib's macros (None, Status, Success, True, ...) break OpenCV's headers.
#include <X11/Xlib.h>

namespace fs = std::filesystem;
using namespace handsight;
using namespace handsight::testing;

namespace {

/// Writes down what the sink asks of the device.
class Recorder final : public PointerBackend {
 public:
  explicit Recorder(std::vector<std::string>& log, cv::Size size = {2048, 1536}) : log_(log), size_(size) {}
  cv::Size size() const override { return size_; }
  void move_to(int x, int y) override { log_.push_back("move " + std::to_string(x) + " " + std::to_string(y)); }
  void press(PointerButton b) override { log_.push_back("press " + name(b)); }
  void release(PointerButton b) override { log_.push_back("release " + name(b)); }
  std::string describe() const override { return "recorder"; }

 private:
  static std::string name(PointerButton b) {
    return b == PointerButton::Left ? "left" : b == PointerButton::Right ? "right" : "middle";
  }
  std::vector<std::string>& log_;
  cv::Size size_;
};

using Log = std::vector<std::string>;

/// The sink's actions for one frame.
Log actions(PointerSink& sink, Log& log, const FrameEvents& f) {
  log.clear();
  sink.write(f);
  return log;
}

std::string error_of(const std::string& spec) {
  try {
    make_pointer_sink(spec);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(PointerSink, TouchDragsAndScalesToTheDevice) {
  Log log;
  PointerSink sink(std::make_unique<Recorder>(log));  // 2048x1536: twice the 1024x768 screen
  EXPECT_EQ(actions(sink, log, frame_of(0, {screen_event(EventType::TouchDown, 0, 4, 100, 200)})),
            (Log{"move 200 400", "press left"}));
  EXPECT_EQ(sink.driver(), 4);
  EXPECT_EQ(actions(sink, log, frame_of(1, {screen_event(EventType::TouchMove, 1, 4, 300, 400)})),
            (Log{"move 600 800"}));
  EXPECT_EQ(actions(sink, log, frame_of(2)), Log{});
  EXPECT_EQ(actions(sink, log, frame_of(3, {screen_event(EventType::TouchUp, 3, 4, 310, 410)})),
            (Log{"move 620 820", "release left"}));
  EXPECT_FALSE(sink.driver());
  // Off-screen is clamped to the device's last pixel.
  EXPECT_EQ(actions(sink, log, frame_of(4, {screen_event(EventType::Fingertip, 4, 0, 5000, -3)})),
            (Log{"move 2047 0"}));
}

TEST(PointerSink, OneTouchDrivesTheLowestIdOfTheFrameAndKeepsIt) {
  Log log;
  PointerSink sink(std::make_unique<Recorder>(log));
  // Two touches come down together: the lower id drives, whatever the order.
  EXPECT_EQ(actions(sink, log,
                    frame_of(0, {screen_event(EventType::TouchDown, 0, 9, 10, 10),
                                 screen_event(EventType::TouchDown, 0, 2, 20, 20)})),
            (Log{"move 40 40", "press left"}));
  EXPECT_EQ(sink.driver(), 2);
  // A lower id arriving later does not take a drag over; the other touches' moves are ignored.
  EXPECT_EQ(actions(sink, log,
                    frame_of(1, {screen_event(EventType::TouchDown, 1, 1, 30, 30),
                                 screen_event(EventType::TouchMove, 1, 9, 11, 11),
                                 screen_event(EventType::TouchMove, 1, 2, 21, 21)})),
            (Log{"move 42 42"}));
  // Hover and clicks while a touch holds the button are ignored.
  EXPECT_EQ(actions(sink, log,
                    frame_of(2, {screen_event(EventType::Fingertip, 2, 0, 500, 500),
                                 screen_event(EventType::Click, 2, 0, 500, 500)})),
            Log{});
  // The driver lifts and a new touch comes down in the same frame: it drives; ids 1 and 9, down
  // since earlier, stay ignored.
  EXPECT_EQ(actions(sink, log,
                    frame_of(3, {screen_event(EventType::TouchUp, 3, 2, 21, 21),
                                 screen_event(EventType::TouchMove, 3, 1, 31, 31),
                                 screen_event(EventType::TouchDown, 3, 5, 50, 50)})),
            (Log{"move 42 42", "release left", "move 100 100", "press left"}));
  EXPECT_EQ(sink.driver(), 5);
  // close() releases the held button: no stuck button after a run.
  log.clear();
  sink.close();
  EXPECT_EQ(log, (Log{"release left"}));
  log.clear();
  sink.close();
  EXPECT_EQ(log, Log{});
}

TEST(PointerSink, HoverMovesClicksPressAndRelease) {
  Log log;
  PointerSink sink(std::make_unique<Recorder>(log));
  // Of several hover events the lowest id's last one moves the pointer, once.
  EXPECT_EQ(actions(sink, log,
                    frame_of(0, {screen_event(EventType::Fingertip, 0, 3, 10, 10),
                                 screen_event(EventType::Hand, 0, 1, 20, 20),
                                 screen_event(EventType::Fingertip, 0, 1, 30, 30)})),
            (Log{"move 60 60"}));
  EXPECT_EQ(actions(sink, log, frame_of(1, {screen_event(EventType::Click, 1, 0, 100, 100)})),
            (Log{"move 200 200", "press left", "release left"}));
  EXPECT_EQ(actions(sink, log, frame_of(2, {screen_event(EventType::Click, 2, 0, 100, 100, "right")})),
            (Log{"move 200 200", "press right", "release right"}));
  EXPECT_FALSE(sink.driver());
}

TEST(PointerSink, MalformedEventsAreSkipped) {
  Log log;
  PointerSink sink(std::make_unique<Recorder>(log));
  Event no_size = screen_event(EventType::TouchDown, 0, 1, 10, 10);
  no_size.data = nlohmann::json::object();
  Event no_screen = screen_event(EventType::Click, 0, 1, 10, 10);
  no_screen.screen.reset();
  Event bad_label = screen_event(EventType::Click, 0, 1, 10, 10, "thumb");
  Event hand_only = Event::make(EventType::Hand, "glove", 0, 0);  // no screen: not pointing
  Event zero_size = screen_event(EventType::Fingertip, 0, 1, 10, 10);
  zero_size.data["screen_size"] = nlohmann::json::array({0, 0});
  EXPECT_EQ(actions(sink, log, frame_of(0, {no_size, no_screen, bad_label, hand_only, zero_size})), Log{});
  EXPECT_FALSE(sink.driver());
  // A driver's touch_up without a position still releases.
  actions(sink, log, frame_of(1, {screen_event(EventType::TouchDown, 1, 1, 10, 10)}));
  Event up = screen_event(EventType::TouchUp, 2, 1, 0, 0);
  up.screen.reset();
  EXPECT_EQ(actions(sink, log, frame_of(2, {up})), (Log{"release left"}));
}

TEST(PointerSink, BadBackendStringsNameTheThing) {
  EXPECT_NE(error_of("wayland").find("'wayland'"), std::string::npos) << error_of("wayland");
  EXPECT_NE(error_of("x11:").find("'x11:'"), std::string::npos) << error_of("x11:");
  EXPECT_NE(error_of("uinput:0x0").find("'uinput:0x0'"), std::string::npos);
  EXPECT_NE(error_of("uinput:wide").find("'uinput:wide'"), std::string::npos);
  // A display nobody serves: the error names it (no X server answers on :987 here).
  ASSERT_FALSE(fs::exists("/tmp/.X11-unix/X987"));
  const std::string msg = error_of("x11::987");
  EXPECT_NE(msg.find("cannot open display ':987'"), std::string::npos) << msg;
  EXPECT_THROW(make_pointer_sink("x11::987"), SinkError);
  EXPECT_THROW(make_pointer_sink("wayland"), InputError);
  // No DISPLAY at all.
  const char* saved = std::getenv("DISPLAY");
  const std::string keep = saved ? saved : "";
  ::unsetenv("DISPLAY");
  EXPECT_NE(error_of("x11").find("DISPLAY is not set"), std::string::npos) << error_of("x11");
  if (saved) ::setenv("DISPLAY", keep.c_str(), 1);
}

// ---- X11 on a real X server -------------------------------------------------------------------

namespace {

struct PointerState {
  int x = -1, y = -1;
  bool button1 = false;
  bool operator==(const PointerState&) const = default;
};

void PrintTo(const PointerState& p, std::ostream* os) {
  *os << "(" << p.x << ", " << p.y << (p.button1 ? ", button 1 down)" : ", no button)");
}

PointerState query(Display* d) {
  Window root_ret, child;
  int rx = 0, ry = 0, wx = 0, wy = 0;
  unsigned mask = 0;
  XQueryPointer(d, DefaultRootWindow(d), &root_ret, &child, &rx, &ry, &wx, &wy, &mask);
  return {rx, ry, (mask & Button1Mask) != 0};
}

/// The button events delivered to the root window so far, as "press 1 @100,200".
std::vector<std::string> button_events(Display* d) {
  XSync(d, False);  // every event the server generated before this round trip is now queued
  std::vector<std::string> out;
  XEvent ev;
  while (XCheckMaskEvent(d, ButtonPressMask | ButtonReleaseMask, &ev))
    out.push_back(std::string(ev.type == ButtonPress ? "press " : "release ") + std::to_string(ev.xbutton.button) +
                  " @" + std::to_string(ev.xbutton.x_root) + "," + std::to_string(ev.xbutton.y_root));
  return out;
}

}  // namespace

TEST(PointerX11, MovesPressesDragsAndReleasesTheRealPointer) {
  if (!have_xvfb()) GTEST_SKIP() << "Xvfb is not installed (Debian package xvfb, in scripts/packages.txt)";
  Xvfb x;
  ASSERT_TRUE(x.running()) << "Xvfb did not start";
  Display* d = open_button_watcher(x);
  ASSERT_NE(d, nullptr);

  auto sink = make_pointer_sink("x11:" + x.display());
  EXPECT_EQ(sink->describe(), "x11 " + x.display() + " (1024x768)");
  sink->write(frame_of(0, {screen_event(EventType::TouchDown, 0, 1, 100, 200)}));
  EXPECT_EQ(query(d), (PointerState{100, 200, true}));
  EXPECT_EQ(button_events(d), std::vector<std::string>{"press 1 @100,200"});

  sink->write(frame_of(1, {screen_event(EventType::TouchMove, 1, 1, 300, 400)}));
  EXPECT_EQ(query(d), (PointerState{300, 400, true})) << "a drag keeps the button down";
  EXPECT_TRUE(button_events(d).empty());

  sink->write(frame_of(2, {screen_event(EventType::TouchUp, 2, 1, 300, 400)}));
  EXPECT_EQ(query(d), (PointerState{300, 400, false}));
  EXPECT_EQ(button_events(d), std::vector<std::string>{"release 1 @300,400"});

  // Hover moves only; a right click presses and releases button 3 where it points.
  sink->write(frame_of(3, {screen_event(EventType::Fingertip, 3, 0, 512, 384)}));
  EXPECT_EQ(query(d), (PointerState{512, 384, false}));
  EXPECT_TRUE(button_events(d).empty());
  sink->write(frame_of(4, {screen_event(EventType::Click, 4, 0, 10, 20, "right")}));
  EXPECT_EQ(button_events(d), (std::vector<std::string>{"press 3 @10,20", "release 3 @10,20"}));

  // A run that ends during a drag leaves no button down.
  sink->write(frame_of(5, {screen_event(EventType::TouchDown, 5, 2, 600, 500)}));
  EXPECT_TRUE(query(d).button1);
  sink->close();
  EXPECT_FALSE(query(d).button1);
  XCloseDisplay(d);
}

TEST(PointerX11, ADisplayThatGoesAwayIsASinkErrorNotAnExitOrSigpipe) {
  if (!have_xvfb()) GTEST_SKIP() << "Xvfb is not installed (Debian package xvfb, in scripts/packages.txt)";
  Xvfb x;
  ASSERT_TRUE(x.running());
  auto sink = make_pointer_sink("x11:" + x.display());
  sink->write(frame_of(0, {screen_event(EventType::Fingertip, 0, 0, 1, 1)}));
  x.kill();
  try {
    for (int f = 1; f < 20; ++f) sink->write(frame_of(f, {screen_event(EventType::Fingertip, f, 0, f, f)}));
    ADD_FAILURE() << "writing to a dead display must throw";
  } catch (const SinkError& e) {
    EXPECT_NE(std::string(e.what()).find("lost the connection to display '" + x.display() + "'"), std::string::npos)
        << e.what();
  }
}

// ---- uinput ---------------------------------------------------------------------------------------

TEST(PointerUinput, MissingDeviceIsAClearErrorNamingIt) {
  try {
    make_uinput_pointer({1024, 768}, "/nonexistent/uinput");
    FAIL() << "expected SinkError";
  } catch (const SinkError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("cannot open /nonexistent/uinput: No such file or directory"), std::string::npos) << m;
    EXPECT_NE(m.find("modprobe uinput"), std::string::npos) << m;
  }
}

TEST(PointerUinput, MakesAnAbsolutePointerOrNamesDevUinput) {
  const int probe = ::open("/dev/uinput", O_RDWR | O_CLOEXEC);
  if (probe < 0) {
    // What happens on this CI machine: no uinput module / no access.
    try {
      make_pointer_sink("uinput");
      FAIL() << "expected SinkError";
    } catch (const SinkError& e) {
      EXPECT_NE(std::string(e.what()).find("/dev/uinput"), std::string::npos) << e.what();
    }
    return;
  }
  ::close(probe);
  auto sink = make_pointer_sink("uinput:800x600");
  const std::string desc = sink->describe();  // "uinput /dev/input/eventN (800x600)"
  ASSERT_NE(desc.find("/dev/input/event"), std::string::npos) << desc;
  const std::string node = desc.substr(desc.find("/dev/"), desc.find(' ', desc.find("/dev/")) - desc.find("/dev/"));
  int fd = -1;
  for (int i = 0; i < 100 && fd < 0; ++i) {  // udev may take a moment to make the node readable
    fd = ::open(node.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_GE(fd, 0) << node;
  libevdev* dev = nullptr;
  ASSERT_EQ(libevdev_new_from_fd(fd, &dev), 0);
  EXPECT_STREQ(libevdev_get_name(dev), "Handsight pointer");
  EXPECT_TRUE(libevdev_has_event_code(dev, EV_ABS, ABS_X));
  EXPECT_EQ(libevdev_get_abs_maximum(dev, ABS_X), 799);
  EXPECT_EQ(libevdev_get_abs_maximum(dev, ABS_Y), 599);
  EXPECT_TRUE(libevdev_has_event_code(dev, EV_KEY, BTN_LEFT));
  EXPECT_TRUE(libevdev_has_event_code(dev, EV_KEY, BTN_TOUCH));
  // A touch_down at the screen's centre arrives as ABS_X/ABS_Y at the range's centre + BTN_LEFT.
  sink->write(frame_of(0, {screen_event(EventType::TouchDown, 0, 1, 512, 384)}));
  bool left = false;
  for (int i = 0; i < 100 && !left; ++i) {
    pollfd p{fd, POLLIN, 0};
    ::poll(&p, 1, 20);
    input_event ev;
    while (libevdev_next_event(dev, LIBEVDEV_READ_FLAG_NORMAL, &ev) == LIBEVDEV_READ_STATUS_SUCCESS)
      left = left || (ev.type == EV_KEY && ev.code == BTN_LEFT && ev.value == 1);
  }
  EXPECT_TRUE(left);
  EXPECT_EQ(libevdev_get_event_value(dev, EV_ABS, ABS_X), 400);
  EXPECT_EQ(libevdev_get_event_value(dev, EV_ABS, ABS_Y), 300);
  sink->close();
  libevdev_free(dev);
  ::close(fd);
}
