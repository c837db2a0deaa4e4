#include "handsight/geometry/calibration.hpp"

namespace handsight::geometry {

nlohmann::json stereo_report_json(const StereoCalibration& c) {
  nlohmann::json pairs = nlohmann::json::array();
  int used = 0;
  for (const auto& p : c.pairs) {
    pairs.push_back({{"name", p.name},
                     {"used", p.used},
                     {"reason", p.reason},
                     {"rms_px", p.rms_px},
                     {"epipolar_px", p.epipolar_px}});
    used += p.used;
  }
  return {{"stereo_rms_px", c.rms_px},
          {"epipolar_error_px", c.epipolar_px},
          {"pairs_used", used},
          {"pairs_total", c.pairs.size()},
          {"left_rms_px", c.left_rms_px},
          {"right_rms_px", c.right_rms_px},
          {"baseline_mm", c.rig.baseline()},
          {"recipe", c.recipe},
          {"pairs", pairs}};
}

}  // namespace handsight::geometry
