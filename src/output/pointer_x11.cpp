// The desktop's pointer on an X display through the XTest extension (what xdotool uses): fake
// motion and button events, delivered by one XSync per frame so they have happened when write()
// returns. A display that goes away mid-run is a SinkError, not Xlib's exit().
#include <pthread.h>
#include <signal.h>

#include <cstdlib>
#include <mutex>
#include <set>

#include "handsight/core/error.hpp"
#include "handsight/output/pointer.hpp"

// Last: Xlib's macros (None, Status, Success, True, ...) break OpenCV's headers.
#include <X11/Xlib.h>
#include <X11/extensions/XTest.h>

namespace handsight {
namespace {

unsigned x11_button(PointerButton b) {
  switch (b) {
    case PointerButton::Left: return Button1;
    case PointerButton::Middle: return Button2;
    case PointerButton::Right: return Button3;
  }
  return Button1;
}

/// Blocks SIGPIPE on this thread while Xlib may write to a server that is gone, and discards the
/// one that became pending: a vanished X server must be an error, not a killed process.
class NoSigpipe {
 public:
  NoSigpipe() {
    sigemptyset(&pipe_);
    sigaddset(&pipe_, SIGPIPE);
    sigset_t pending;
    sigpending(&pending);
    was_pending_ = sigismember(&pending, SIGPIPE);
    pthread_sigmask(SIG_BLOCK, &pipe_, &old_);
  }
  ~NoSigpipe() {
    sigset_t pending;
    sigpending(&pending);
    if (!was_pending_ && sigismember(&pending, SIGPIPE)) {
      const timespec zero{0, 0};
      sigtimedwait(&pipe_, nullptr, &zero);
    }
    pthread_sigmask(SIG_SETMASK, &old_, nullptr);
  }
  NoSigpipe(const NoSigpipe&) = delete;
  NoSigpipe& operator=(const NoSigpipe&) = delete;

 private:
  sigset_t pipe_, old_;
  bool was_pending_ = false;
};

// Xlib's default I/O error handler prints and calls exit() before a display's exit handler can
// run. One process-wide handler (installed once, chaining to the previous one for displays that
// are not ours) returns quietly for our displays, so their exit handler marks them lost instead.
std::mutex g_displays_mutex;
std::set<Display*> g_our_displays;
XIOErrorHandler g_previous_io_handler = nullptr;

int on_io_error(Display* d) {
  {
    std::lock_guard lock(g_displays_mutex);
    if (g_our_displays.count(d)) return 0;
  }
  return g_previous_io_handler ? g_previous_io_handler(d) : 0;
}

void adopt_display(Display* d) {
  static std::once_flag installed;
  std::call_once(installed, [] { g_previous_io_handler = XSetIOErrorHandler(on_io_error); });
  std::lock_guard lock(g_displays_mutex);
  g_our_displays.insert(d);
}

void forget_display(Display* d) {
  std::lock_guard lock(g_displays_mutex);
  g_our_displays.erase(d);
}

class X11Pointer final : public PointerBackend {
 public:
  explicit X11Pointer(const std::string& display) {
    const char* env = std::getenv("DISPLAY");
    name_ = display.empty() ? (env ? env : "") : display;
    if (name_.empty())
      throw SinkError("mouse 'x11': no display: DISPLAY is not set (is X running? set DISPLAY or use x11:DISPLAY)");
    dpy_ = XOpenDisplay(name_.c_str());
    if (!dpy_) throw SinkError("mouse 'x11': cannot open display '" + name_ + "' (is X running? set DISPLAY)");
    int event_base = 0, error_base = 0, major = 0, minor = 0;
    if (!XTestQueryExtension(dpy_, &event_base, &error_base, &major, &minor)) {
      XCloseDisplay(dpy_);
      throw SinkError("mouse 'x11': display '" + name_ + "' has no XTEST extension (needed to drive the pointer)");
    }
    // Without this Xlib calls exit() when the server goes away; with it the display is marked dead
    // and every later call returns at once, which sync() turns into a SinkError.
    adopt_display(dpy_);
    XSetIOErrorExitHandler(
        dpy_, [](Display*, void* self) { static_cast<X11Pointer*>(self)->lost_ = true; }, this);
    const int screen = DefaultScreen(dpy_);
    size_ = {DisplayWidth(dpy_, screen), DisplayHeight(dpy_, screen)};
  }
  ~X11Pointer() override {
    NoSigpipe guard;
    forget_display(dpy_);
    if (!lost_) XCloseDisplay(dpy_);  // a dead connection is left alone (Xlib may not free it safely)
  }
  cv::Size size() const override { return size_; }
  void move_to(int x, int y) override {
    check();
    NoSigpipe guard;
    XTestFakeMotionEvent(dpy_, DefaultScreen(dpy_), x, y, CurrentTime);
  }
  void press(PointerButton b) override {
    check();
    NoSigpipe guard;
    XTestFakeButtonEvent(dpy_, x11_button(b), True, CurrentTime);
  }
  void release(PointerButton b) override {
    check();
    NoSigpipe guard;
    XTestFakeButtonEvent(dpy_, x11_button(b), False, CurrentTime);
  }
  void sync() override {
    check();
    {
      NoSigpipe guard;
      XSync(dpy_, False);
    }
    check();
  }
  std::string describe() const override { return "x11 " + name_; }

 private:
  void check() const {
    if (lost_) throw SinkError("mouse 'x11': lost the connection to display '" + name_ + "'");
  }

  std::string name_;
  Display* dpy_ = nullptr;
  cv::Size size_;
  bool lost_ = false;
};

}  // namespace

std::unique_ptr<PointerBackend> make_x11_pointer(const std::string& display) {
  return std::make_unique<X11Pointer>(display);
}

}  // namespace handsight
