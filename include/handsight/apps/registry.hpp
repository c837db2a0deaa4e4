#pragma once
// The one list of apps (src/apps/registry.cpp). `handsight run NAME`, `handsight demo`, the
// studio and library users find an app here by name.
#include <string>
#include <vector>

#include "handsight/core/app.hpp"

namespace handsight {

/// Every app, built or not (an app not built yet has no `create`), in display order.
const std::vector<AppSpec>& app_specs();
/// nullptr when there is no app of that name.
const AppSpec* find_app(const std::string& name);

}  // namespace handsight
