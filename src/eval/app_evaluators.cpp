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

}  // namespace

std::unique_ptr<AppEvaluator> make_app_evaluator(const std::string& name) {
  if (name == "glove") return std::make_unique<GloveEvaluator>();
  return nullptr;
}

}  // namespace handsight
