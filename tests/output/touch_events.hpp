#pragma once
// Building the events the desk and board apps emit: touches, hover and clicks on a calibrated
// screen of `kScreen` pixels, at 30 frames per second.
#include <nlohmann/json.hpp>

#include "handsight/core/sink.hpp"

namespace handsight::testing {

inline constexpr double kFps = 30.0;
inline constexpr int kScreenW = 1024, kScreenH = 768;

inline Event screen_event(EventType type, int64_t frame, int id, double x, double y, const char* label = "") {
  Event e = Event::make(type, "desk", frame, static_cast<double>(frame) / kFps);
  e.id = id;
  e.label = label;
  e.screen = cv::Point2d(x, y);
  e.data["screen_size"] = nlohmann::json::array({kScreenW, kScreenH});
  return e;
}

inline FrameEvents frame_of(int64_t frame, std::vector<Event> events = {}) {
  FrameEvents f;
  f.frame = frame;
  f.t = static_cast<double>(frame) / kFps;
  f.events = std::move(events);
  return f;
}

}  // namespace handsight::testing
