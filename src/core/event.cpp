#include "handsight/core/event.hpp"

#include <array>
#include <utility>

#include "handsight/core/error.hpp"

namespace handsight {
namespace {
constexpr std::array<std::pair<EventType, const char*>, 12> kNames{{
    {EventType::Frame, "frame"},
    {EventType::Pose, "pose"},
    {EventType::Hand, "hand"},
    {EventType::Fingertip, "fingertip"},
    {EventType::Head, "head"},
    {EventType::TouchDown, "touch_down"},
    {EventType::TouchMove, "touch_move"},
    {EventType::TouchUp, "touch_up"},
    {EventType::Click, "click"},
    {EventType::Gesture, "gesture"},
    {EventType::Warning, "warning"},
    {EventType::Status, "status"},
}};

template <class P>
nlohmann::json point_json(const P& p);
template <>
nlohmann::json point_json(const cv::Point2d& p) {
  return {p.x, p.y};
}
template <>
nlohmann::json point_json(const cv::Point3d& p) {
  return {p.x, p.y, p.z};
}

std::vector<double> numbers(const nlohmann::json& j, const char* key, size_t n) {
  const auto& v = j.at(key);
  if (!v.is_array() || v.size() != n)
    throw InputError(std::string("event key '") + key + "' must be an array of " + std::to_string(n) + " numbers");
  std::vector<double> out;
  for (const auto& x : v) {
    if (!x.is_number()) throw InputError(std::string("event key '") + key + "' must hold numbers only");
    out.push_back(x.get<double>());
  }
  return out;
}
}  // namespace

const char* to_string(EventType t) {
  for (const auto& [k, n] : kNames)
    if (k == t) return n;
  return "?";
}

EventType event_type_from_string(const std::string& name) {
  for (const auto& [k, n] : kNames)
    if (name == n) return k;
  throw InputError("unknown event type '" + name + "'");
}

Event Event::make(EventType type, std::string app, int64_t frame, double t) {
  Event e;
  e.type = type;
  e.app = std::move(app);
  e.frame = frame;
  e.t = t;
  return e;
}

nlohmann::json to_json(const Event& e) {
  nlohmann::json j;
  j["type"] = to_string(e.type);
  if (!e.app.empty()) j["app"] = e.app;
  if (e.frame >= 0) j["frame"] = e.frame;
  j["t"] = e.t;
  if (e.id >= 0) j["id"] = e.id;
  if (!e.label.empty()) j["label"] = e.label;
  if (e.score) j["score"] = *e.score;
  if (e.image) j["image"] = point_json(*e.image);
  if (e.world) j["world"] = point_json(*e.world);
  if (e.screen) j["screen"] = point_json(*e.screen);
  if (!e.data.is_null() && !(e.data.is_object() && e.data.empty())) j["data"] = e.data;
  return j;
}

Event event_from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw InputError("event must be a JSON object");
  if (!j.contains("type") || !j["type"].is_string()) throw InputError("event needs a string 'type'");
  try {
    Event e;
    e.type = event_type_from_string(j["type"].get<std::string>());
    if (j.contains("app")) e.app = j["app"].get<std::string>();
    if (j.contains("frame")) e.frame = j["frame"].get<int64_t>();
    if (j.contains("t")) e.t = j["t"].get<double>();
    if (j.contains("id")) e.id = j["id"].get<int>();
    if (j.contains("label")) e.label = j["label"].get<std::string>();
    if (j.contains("score")) e.score = j["score"].get<double>();
    if (j.contains("image")) {
      auto v = numbers(j, "image", 2);
      e.image = cv::Point2d(v[0], v[1]);
    }
    if (j.contains("world")) {
      auto v = numbers(j, "world", 3);
      e.world = cv::Point3d(v[0], v[1], v[2]);
    }
    if (j.contains("screen")) {
      auto v = numbers(j, "screen", 2);
      e.screen = cv::Point2d(v[0], v[1]);
    }
    if (j.contains("data")) e.data = j["data"];
    return e;
  } catch (const nlohmann::json::exception& ex) {
    throw InputError(std::string("malformed event: ") + ex.what());
  }
}

std::string to_json_line(const Event& e) { return to_json(e).dump(); }

}  // namespace handsight
