#pragma once
#include "handsight/core/app.hpp"

namespace handsight {
/// `run view`: reports every frame (size, timestamp, measured fps, dropped frames).
AppSpec view_app_spec();
}  // namespace handsight
