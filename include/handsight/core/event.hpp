#pragma once
// One typed event model for every app, serialised as one JSON object per line.
//   {"type":"pose","app":"glove","frame":12,"t":0.4,"id":0,"label":"fist","score":0.02,
//    "image":[320.5,240.1],"world":[10,20,600],"screen":[800,450],"data":{...}}
// Keys that do not apply are left out.
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core/types.hpp>

namespace handsight {

enum class EventType {
  Frame,      ///< per-frame report (view app: size, fps, dropped)
  Pose,       ///< a recognised hand pose (glove)
  Hand,       ///< a hand position (2-D and/or 3-D)
  Fingertip,  ///< a fingertip position
  Head,       ///< a head position
  TouchDown,  ///< contact with a surface starts
  TouchMove,  ///< contact continues at a new place
  TouchUp,    ///< contact ends
  Click,      ///< a mouse-like click (board)
  Gesture,    ///< a recognised gesture
  Warning,    ///< something the user should know (glove leaving the frame, ...)
  Status,     ///< run-level information (start, end, statistics)
};

const char* to_string(EventType t);
/// Throws InputError for an unknown name.
EventType event_type_from_string(const std::string& name);

struct Event {
  EventType type = EventType::Status;
  std::string app;
  int64_t frame = -1;  ///< index of the frame it came from (-1 = none)
  double t = 0.0;      ///< timestamp of that frame, seconds
  int id = -1;         ///< track / hand identity (-1 = none)
  std::string label;   ///< pose / gesture / warning name
  std::optional<double> score;
  std::optional<cv::Point2d> image;                ///< pixel position in the (left) image
  std::optional<cv::Point3d> world;                ///< millimetres, camera / rig frame
  std::optional<cv::Point2d> screen;               ///< screen pixels
  nlohmann::json data = nlohmann::json::object();  ///< app-specific extras

  static Event make(EventType type, std::string app, int64_t frame, double t);
};

nlohmann::json to_json(const Event& e);
/// Throws InputError when a key has the wrong type or the type is unknown.
Event event_from_json(const nlohmann::json& j);
/// One line, no trailing newline.
std::string to_json_line(const Event& e);

}  // namespace handsight
