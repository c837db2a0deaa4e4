#pragma once
// `handsight eval disparity`: default matcher vs OpenCV's StereoBM/StereoSGBM defaults on
// the Middlebury Aloe pair shipped with opencv-doc (see docs/geometry.md).
#include <string>

#include <nlohmann/json.hpp>

#include "handsight/eval/entries.hpp"

namespace handsight::geometry {

nlohmann::json eval_disparity(const RunOptions& options);

}  // namespace handsight::geometry
