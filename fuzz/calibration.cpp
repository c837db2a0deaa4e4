// Camera and stereo calibration YAML (geometry/calibration.hpp) and a source's calibration
// document (core/source.hpp: --calibration FILE).
#include "fuzz_util.hpp"
#include "handsight/core/source.hpp"
#include "handsight/geometry/calibration.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace handsight;
  const std::string path = fuzz::as_file(data, size, ".yml");
  fuzz::expect_clean([&] { geometry::read_camera_calibration(path); });
  fuzz::expect_clean([&] { geometry::read_stereo_calibration(path); });
  fuzz::expect_clean([&] { SourceCalibration::load(path).open(); });
  return 0;
}
