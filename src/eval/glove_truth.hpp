#pragma once
// The one scoring rule for the glove against sim:glove truth, shared by `eval glove` (the
// tracker with its diagnostics) and the app's evaluator (the demo run's events).
#include <cmath>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

namespace handsight {

/// A frame is scored when its truth shows a held pose (not a transition) with the hand in view.
inline bool glove_frame_scored(const nlohmann::json& truth) {
  return truth.is_object() && truth.contains("pose") && !truth.value("transition", false) &&
         truth.value("in_frame", true);
}

/// The truth's glove rotation is `rotation` (degrees, to 1e-6); false when the truth has none.
inline bool same_glove_rotation(const nlohmann::json& truth, const cv::Vec3d& rotation) {
  if (!truth.contains("rotation") || !truth["rotation"].is_array() || truth["rotation"].size() != 3) return false;
  for (int k = 0; k < 3; ++k)
    if (std::abs(truth["rotation"][k].get<double>() - rotation[k]) >= 1e-6) return false;
  return true;
}

}  // namespace handsight
