// The gestures database, a binary file (apps/gestures/gestures.hpp: GestureModel::parse).
#include "fuzz_util.hpp"
#include "handsight/apps/gestures/gestures.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  handsight::fuzz::expect_clean(
      [&] { handsight::GestureModel::parse(handsight::fuzz::text(data, size), "fuzz"); });
  return 0;
}
