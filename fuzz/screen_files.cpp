// The desk's screen calibration and the board's corner calibration files (geometry/).
#include "fuzz_util.hpp"
#include "handsight/geometry/corners.hpp"
#include "handsight/geometry/screen_calibration.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace handsight;
  const std::string path = fuzz::as_file(data, size, ".yml");
  fuzz::expect_clean([&] { geometry::ScreenCalibration::load(path); });
  fuzz::expect_clean([&] { geometry::CornerCalibration::load(path); });
  return 0;
}
