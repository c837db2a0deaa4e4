// PointerSink: touches, hover and clicks -> one pointer's moves and button presses (semantics in
// pointer.hpp), and the backend string.
#include "handsight/output/pointer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "handsight/core/error.hpp"
#include "screen_point.hpp"

namespace handsight {
namespace {

/// The button a click's label names, or nothing for an unknown one.
std::optional<PointerButton> click_button(const std::string& label) {
  if (label.empty() || label == "left") return PointerButton::Left;
  if (label == "right") return PointerButton::Right;
  if (label == "middle") return PointerButton::Middle;
  return std::nullopt;
}

bool is_touch(EventType t) { return t == EventType::TouchDown || t == EventType::TouchMove || t == EventType::TouchUp; }

}  // namespace

PointerSink::PointerSink(std::unique_ptr<PointerBackend> backend)
    : backend_(std::move(backend)), skips_(std::make_unique<output_detail::SkipReport>("pointer")) {
  if (!backend_) throw Error("PointerSink: no backend");
}

PointerSink::~PointerSink() {
  try {
    release_held();
  } catch (...) {
  }
}

cv::Point PointerSink::device_point(cv::Point2d n) const {
  const cv::Size s = backend_->size();
  return {std::clamp(static_cast<int>(std::lround(n.x * s.width)), 0, std::max(0, s.width - 1)),
          std::clamp(static_cast<int>(std::lround(n.y * s.height)), 0, std::max(0, s.height - 1))};
}

void PointerSink::release_held() {
  if (!held_) return;
  held_ = false;
  driver_.reset();
  backend_->release(PointerButton::Left);
  backend_->sync();
}

void PointerSink::write(const FrameEvents& f) {
  const auto& events = f.events;
  // A touch starts driving only at its touch_down, and only when none drives: the lowest id among
  // the touch_downs from event `i` on (so a touch that comes down after the driver's up in the
  // same frame can take over).
  const auto lowest_down_from = [&](size_t i) {
    std::optional<int> id;
    for (; i < events.size(); ++i)
      if (events[i].type == EventType::TouchDown && output_detail::normalised_screen(events[i]) &&
          (!id || events[i].id < *id))
        id = events[i].id;
    return id;
  };
  std::optional<int> starter = driver_ ? std::nullopt : lowest_down_from(0);
  std::optional<int> hover_id;
  cv::Point hover;
  bool acted = false;
  for (size_t i = 0; i < events.size(); ++i) {
    const Event& e = events[i];
    const bool touch = is_touch(e.type);
    const bool pointing = e.type == EventType::Fingertip || e.type == EventType::Hand;
    if (!touch && !pointing && e.type != EventType::Click) continue;
    const auto n = output_detail::normalised_screen(e);
    if (touch) {
      const bool drives = driver_ ? *driver_ == e.id : (e.type == EventType::TouchDown && starter == e.id);
      if (!drives) continue;
      if (n) {
        const cv::Point p = device_point(*n);
        backend_->move_to(p.x, p.y);
        acted = true;
      } else if (e.type != EventType::TouchUp) {
        skips_->skipped(e, "no screen position or data.screen_size [W, H]");
        continue;
      }
      if (e.type == EventType::TouchDown && !driver_) {
        driver_ = e.id;
        held_ = true;
        backend_->press(PointerButton::Left);
      } else if (e.type == EventType::TouchUp) {
        held_ = false;
        driver_.reset();
        backend_->release(PointerButton::Left);
        starter = lowest_down_from(i + 1);
        acted = true;
      }
      continue;
    }
    if (driver_) continue;  // a touch holds the button: hover and clicks would break its drag
    if (!n) {
      // Hands and fingertips without a screen position are normal (no calibrated screen).
      if (e.type == EventType::Click) skips_->skipped(e, "no screen position or data.screen_size [W, H]");
      continue;
    }
    if (pointing) {
      if (!hover_id || e.id <= *hover_id) {
        hover_id = e.id;
        hover = device_point(*n);
      }
      continue;
    }
    const auto button = click_button(e.label);
    if (!button) {
      skips_->skipped(e, "unknown button label (use left, right or middle)");
      continue;
    }
    const cv::Point p = device_point(*n);
    backend_->move_to(p.x, p.y);
    backend_->press(*button);
    backend_->release(*button);
    acted = true;
  }
  if (hover_id && !driver_) {
    backend_->move_to(hover.x, hover.y);
    acted = true;
  }
  if (acted) backend_->sync();
}

void PointerSink::close() { release_held(); }

std::string PointerSink::describe() const {
  const cv::Size s = backend_->size();
  return backend_->describe() + " (" + std::to_string(s.width) + "x" + std::to_string(s.height) + ")";
}

std::unique_ptr<EventSink> make_pointer_sink(const std::string& spec) {
  const auto colon = spec.find(':');
  const std::string backend = spec.substr(0, colon);
  const bool has_arg = colon != std::string::npos;
  const std::string arg = has_arg ? spec.substr(colon + 1) : "";
  if (backend == "x11") {
    if (has_arg && arg.empty())
      throw InputError("mouse '" + spec + "': expected x11 (the display in $DISPLAY) or x11:DISPLAY, e.g. x11::0");
    return std::make_unique<PointerSink>(make_x11_pointer(arg));
  }
  if (backend == "uinput") {
    cv::Size range(1024, 768);
    if (has_arg) {
      int w = 0, h = 0;
      char tail = 0;
      if (std::sscanf(arg.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < 2 || h < 2 || w > 65536 || h > 65536)
        throw InputError("mouse '" + spec + "': expected uinput or uinput:WxH with W, H in 2-65536");
      range = {w, h};
    }
    return std::make_unique<PointerSink>(make_uinput_pointer(range));
  }
  throw InputError("mouse '" + spec + "': unknown pointer backend (use x11, x11:DISPLAY, uinput or uinput:WxH)");
}

}  // namespace handsight
