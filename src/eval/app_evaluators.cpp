// One evaluator per app: the app's events for a frame against that frame's simulator truth.
#include <cmath>

#include "glove_truth.hpp"
#include "handsight/core/stats.hpp"
#include "handsight/eval/app_eval.hpp"

namespace handsight {
namespace {

/// glove: top-1 pose, pose + rotation, and hand position error on the scored frames
/// (glove_truth.hpp: the same rule `eval glove` applies to the tracker).
class GloveEvaluator final : public AppEvaluator {
 public:
  void add(const Frame& f, const std::vector<Event>& events) override {
    const auto& t = f.truth;
    if (!glove_frame_scored(t)) return;
    ++scored_;
    const Event* pose = nullptr;
    for (const auto& e : events)
      if (e.type == EventType::Pose) pose = &e;
    if (!pose) return;
    if (pose->label == t.value("pose", std::string())) {
      ++correct_;
      const auto& rot = pose->data.contains("rotation") ? pose->data["rotation"] : nlohmann::json();
      if (rot.is_array() && rot.size() == 3)
        correct_rotation_ += same_glove_rotation(t, {rot[0].get<double>(), rot[1].get<double>(), rot[2].get<double>()});
    }
    if (pose->image && t.contains("hand") && t["hand"].contains("center")) {
      const auto& c = t["hand"]["center"];
      position_errors_.push_back(std::hypot(pose->image->x - c[0].get<double>(), pose->image->y - c[1].get<double>()));
    }
  }
  nlohmann::json result() const override {
    if (scored_ == 0) return nlohmann::json::object();
    return {{"frames_scored", scored_},
            {"top1_accuracy", static_cast<double>(correct_) / scored_},
            {"rotation_accuracy", static_cast<double>(correct_rotation_) / scored_},
            {"position_error_px", median(position_errors_)}};
  }

 private:
  int64_t scored_ = 0, correct_ = 0, correct_rotation_ = 0;
  std::vector<double> position_errors_;
};

/// mocap: 3-D error of the head and hand events against the truth points (mid-face surface,
/// palm centres) on frames where both views see them, and the share of hand events whose label
/// is the truth's side.
class MocapEvaluator final : public AppEvaluator {
 public:
  void add(const Frame& f, const std::vector<Event>& events) override {
    const auto& t = f.truth;
    if (!t.is_object() || !t.contains("head")) return;
    auto seen = [](const nlohmann::json& p) {
      return p.value("visible_left", false) && p.value("visible_right", false);
    };
    auto world = [](const nlohmann::json& p) {
      return cv::Point3d(p["world"][0].get<double>(), p["world"][1].get<double>(), p["world"][2].get<double>());
    };
    for (const auto& e : events) {
      if (!e.world) continue;
      if (e.type == EventType::Head && seen(t["head"])) head_.push_back(cv::norm(*e.world - world(t["head"])));
      if (e.type != EventType::Hand) continue;
      for (const auto& h : t["hands"]) {
        if (h.value("side", std::string()) != e.label || !seen(h)) continue;
        const double err = cv::norm(*e.world - world(h));
        hand_.push_back(err);
        ++hand_events_;
        // The label is right when this hand's truth is nearer than the other's.
        bool nearest = true;
        for (const auto& o : t["hands"])
          if (o.value("side", std::string()) != e.label && cv::norm(*e.world - world(o)) < err) nearest = false;
        hand_labels_right_ += nearest;
      }
    }
  }
  nlohmann::json result() const override {
    if (head_.empty() && hand_.empty()) return nlohmann::json::object();
    return {{"head_error_mm_median", head_.empty() ? 0.0 : median(head_)},
            {"hand_error_mm_median", hand_.empty() ? 0.0 : median(hand_)},
            {"hand_label_accuracy", hand_events_ ? double(hand_labels_right_) / double(hand_events_) : 0.0}};
  }

 private:
  std::vector<double> head_, hand_;
  int64_t hand_events_ = 0, hand_labels_right_ = 0;
};

/// gestures: the per-frame pose class against sim:depth's gesture, the share of frames with a
/// hand, and how many gesture events (dynamic ones apart) the grammar fired.
class GesturesEvaluator final : public AppEvaluator {
 public:
  void add(const Frame& f, const std::vector<Event>& events) override {
    for (const auto& e : events)
      if (e.type == EventType::Gesture) ++(e.data.value("dynamic", false) ? dynamic_ : static_);
    if (!f.truth.is_object() || !f.truth.contains("gesture_name")) return;
    ++scored_;
    for (const auto& e : events)
      if (e.type == EventType::Pose) {
        ++hands_;
        correct_ += e.label == f.truth["gesture_name"].get<std::string>();
      }
  }
  nlohmann::json result() const override {
    if (scored_ == 0) return nlohmann::json::object();
    return {{"frames_scored", scored_},
            {"pose_accuracy", double(correct_) / scored_},
            {"hand_found_rate", double(hands_) / scored_},
            {"static_gesture_events", static_},
            {"dynamic_gesture_events", dynamic_}};
  }

 private:
  int64_t scored_ = 0, hands_ = 0, correct_ = 0, static_ = 0, dynamic_ = 0;
};

}  // namespace

std::unique_ptr<AppEvaluator> make_app_evaluator(const std::string& name) {
  if (name == "glove") return std::make_unique<GloveEvaluator>();
  if (name == "mocap") return std::make_unique<MocapEvaluator>();
  if (name == "gestures") return std::make_unique<GesturesEvaluator>();
  return nullptr;
}

}  // namespace handsight
