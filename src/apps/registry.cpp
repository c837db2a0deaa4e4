// The one list of apps: each app folder's spec function. (An AppSpec without `create` is an
// app that is not built yet; `run` says so.)
#include "handsight/apps/registry.hpp"

#include "handsight/apps/board/board.hpp"
#include "handsight/apps/desk/desk.hpp"
#include "handsight/apps/gestures/gestures.hpp"
#include "handsight/apps/glove/glove.hpp"
#include "handsight/apps/mocap/mocap.hpp"
#include "handsight/apps/view/view.hpp"

namespace handsight {

const std::vector<AppSpec>& app_specs() {
  static const std::vector<AppSpec> specs = {
      view_app_spec(),
      glove_app_spec(),
      mocap_app_spec(),
      board_app_spec(),
      desk_app_spec(),
      gestures_app_spec(),
  };
  return specs;
}

const AppSpec* find_app(const std::string& name) {
  for (const auto& s : app_specs())
    if (s.name == name) return &s;
  return nullptr;
}

}  // namespace handsight
