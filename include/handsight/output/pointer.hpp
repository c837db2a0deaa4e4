#pragma once
// The real pointer, driven by touches, pointing and clicks: the desktop's own (X11 through XTest)
// or a virtual absolute pointer device (Linux uinput through libevdev), selected by one string:
//   x11             the display in $DISPLAY
//   x11:DISPLAY     that display, e.g. x11::0
//   uinput[:WxH]    a new absolute pointer with axes 0..W-1 x 0..H-1 (default 1024x768, the apps'
//                   screen); the desktop maps the whole range onto the whole screen
//
// Semantics per event (positions: `screen` scaled from `data.screen_size` to the device's pixels):
//   touch_down       move there + press left        touch_move  move (a drag while pressed)
//   touch_up         move there (if given) + release fingertip / hand with `screen`: move only
//   click            move + press + release of `label` ("left" default, "right", "middle")
// One touch drives the pointer: when none does, the lowest id among the frame's touch_downs takes
// it until its touch_up; other touches are ignored for as long as they last (a second finger must
// not yank a drag). While a touch drives, hover and click events are ignored too (the button is
// held). Of a frame's hover events the lowest id's last one moves the pointer. Events without
// `screen` or `data.screen_size` are skipped (logged once). close(), abort() and the destructor
// release a held button, so a run never leaves the desktop with a stuck button.
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core/types.hpp>

#include "handsight/core/sink.hpp"

namespace handsight {

namespace output_detail {
class SkipReport;
}

enum class PointerButton { Left, Middle, Right };

/// A pointer device. Positions are device pixels, 0..size()-1. Throws SinkError when the device
/// fails (display gone, write error).
class PointerBackend {
 public:
  virtual ~PointerBackend() = default;
  virtual cv::Size size() const = 0;
  virtual void move_to(int x, int y) = 0;
  virtual void press(PointerButton b) = 0;
  virtual void release(PointerButton b) = 0;
  /// Delivers what was queued; called at the end of each frame.
  virtual void sync() {}
  virtual std::string describe() const = 0;
};

/// The X display `display` ("" = $DISPLAY) through XTest. Throws SinkError "cannot open display
/// ':99' (is X running? set DISPLAY)", or naming the missing XTEST extension.
std::unique_ptr<PointerBackend> make_x11_pointer(const std::string& display = "");

/// A virtual absolute pointer (ABS_X 0..W-1, ABS_Y 0..H-1, BTN_LEFT/RIGHT/MIDDLE, BTN_TOUCH with
/// the left button) created through `uinput_path`. Throws SinkError naming the path and the errno
/// reason (with the fix: `sudo modprobe uinput`, write access to it).
std::unique_ptr<PointerBackend> make_uinput_pointer(cv::Size range = {1024, 768},
                                                    const std::string& uinput_path = "/dev/uinput");

/// The events -> pointer actions of the header comment, on any backend.
class PointerSink final : public EventSink {
 public:
  explicit PointerSink(std::unique_ptr<PointerBackend> backend);
  ~PointerSink() override;
  PointerSink(const PointerSink&) = delete;
  PointerSink& operator=(const PointerSink&) = delete;
  void write(const FrameEvents& f) override;
  /// Releases a held button.
  void close() override;
  /// "x11 :99 (1024x768)", "uinput /dev/input/event7 (1024x768)".
  std::string describe() const override;
  /// The touch id driving the pointer, if one does.
  std::optional<int> driver() const { return driver_; }

 private:
  cv::Point device_point(cv::Point2d normalised) const;
  void release_held();

  std::unique_ptr<PointerBackend> backend_;
  std::optional<int> driver_;
  bool held_ = false;  ///< the driver's left button is down
  std::unique_ptr<output_detail::SkipReport> skips_;
};

/// "x11", "x11:DISPLAY", "uinput", "uinput:WxH". Throws InputError for an unknown backend or a
/// malformed one (naming the string), SinkError when the device cannot be opened.
std::unique_ptr<EventSink> make_pointer_sink(const std::string& backend_spec);

}  // namespace handsight
