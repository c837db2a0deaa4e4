#pragma once
// The synthetic camera: `sim:SCENE[?frames=N&seed=S&...]` renders a scene with exact
// ground truth in Frame::truth.
#include <memory>

#include "handsight/core/source.hpp"

namespace handsight {

/// Throws InputError for an unknown scene or a bad option.
std::unique_ptr<Source> open_sim_source(const SourceSpec& spec);

}  // namespace handsight
