// The one list of apps. An app that is not built yet has no `create` and `run` says so.
// When an app lands, replace its placeholder line with its spec function.
#include "handsight/apps/glove.hpp"
#include "handsight/apps/view.hpp"
#include "handsight/core/app.hpp"

namespace handsight {

const std::vector<AppSpec>& app_specs() {
  static const std::vector<AppSpec> specs = {
      view_app_spec(),
      glove_app_spec(),
      {"mocap", "stereo head-and-hands motion capture (seed 001)", "sim:mocap", 300, nullptr},
      {"board", "virtual smart board: hand over a projected screen drives the mouse (seed 002)", "sim:board", 300, nullptr},
      {"desk", "3-D fingertip pointing and touch on an augmented desk (seed 003)", "sim:desk", 300, nullptr},
      {"gestures", "depth + colour gesture recognition by signal cross-correlation (seed 004)", "sim:depth", 300, nullptr},
  };
  return specs;
}

const AppSpec* find_app(const std::string& name) {
  for (const auto& s : app_specs())
    if (s.name == name) return &s;
  return nullptr;
}

}  // namespace handsight
