// One evaluator per app: the app's events for a frame against that frame's simulator truth.
#include <cmath>

#include "handsight/core/stats.hpp"
#include "handsight/eval/app_eval.hpp"

namespace handsight {
namespace {

/// glove: top-1 pose, pose + rotation, and hand position error, on the frames whose truth
/// shows a held pose in view (transitions and frames with the hand out of view are not
/// scored) — the same rule `eval glove` applies to the tracker.
class GloveEvaluator final : public AppEvaluator {
 public:
  void add(const Frame& f, const std::vector<Event>& events) override {
    const auto& t = f.truth;
    if (!t.is_object() || !t.contains("pose")) return;
    if (t.value("transition", false) || !t.value("in_frame", true)) return;
    ++scored_;
    const Event* pose = nullptr;
    for (const auto& e : events)
      if (e.type == EventType::Pose) pose = &e;
    if (!pose) return;
    if (pose->label == t.value("pose", std::string())) {
      ++correct_;
      const auto& rot = pose->data.contains("rotation") ? pose->data["rotation"] : nlohmann::json();
      if (t.contains("rotation") && t["rotation"].is_array() && t["rotation"].size() == 3 && rot.is_array() &&
          rot.size() == 3) {
        bool same = true;
        for (int k = 0; k < 3; ++k)
          same = same && std::abs(t["rotation"][k].get<double>() - rot[k].get<double>()) < 1e-6;
        correct_rotation_ += same;
      }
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

}  // namespace

std::unique_ptr<AppEvaluator> make_app_evaluator(const std::string& name) {
  if (name == "glove") return std::make_unique<GloveEvaluator>();
  return nullptr;
}

}  // namespace handsight
