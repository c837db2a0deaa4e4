#pragma once
// `handsight eval disparity`: default matcher vs OpenCV's StereoBM/StereoSGBM defaults on
// the Middlebury Aloe pair shipped with opencv-doc (see docs/geometry.md).
#include <string>

#include <nlohmann/json.hpp>

#include "handsight/core/registry.hpp"

namespace handsight::geometry {

/// Folder of OpenCV's sample data (left01.jpg..., aloeL.jpg ...), installed by opencv-doc.
std::string opencv_sample_data_dir();

nlohmann::json eval_disparity(const RunOptions& options);

}  // namespace handsight::geometry
