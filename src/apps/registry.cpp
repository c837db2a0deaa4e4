// The one list of apps. An app that is not built yet has no `create` and `run` says so.
// When an app lands, replace its placeholder line with its spec function.
#include "handsight/apps/registry.hpp"

#include "handsight/apps/board/board.hpp"
#include "handsight/apps/desk/desk.hpp"
#include "handsight/apps/gestures/gestures.hpp"
#include "handsight/apps/glove/glove.hpp"
#include "handsight/apps/mocap/mocap.hpp"
#include "handsight/apps/view/view.hpp"

namespace handsight {

namespace {
AppSpec not_built(const char* name, const char* summary, const char* source) {
  AppSpec s;
  s.name = name, s.summary = summary, s.default_source = source;
  return s;
}
}  // namespace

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
