#pragma once
// `handsight bench stereo_calib`: Handsight's stereo calibration recipe next to OpenCV's
// stereo_calib sample recipe on the sample's own 13 pairs (opencv-doc).
#include <nlohmann/json.hpp>

#include "handsight/eval/entries.hpp"

namespace handsight {

nlohmann::json bench_stereo_calib(const RunOptions& options);

}  // namespace handsight
