// The board's model file (hand + digit classifiers) and its skin table (segment/skin.hpp).
#include "fuzz_util.hpp"
#include "handsight/apps/board/board.hpp"
#include "handsight/segment/skin.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace handsight;
  const std::string path = fuzz::as_file(data, size, ".yml");
  fuzz::expect_clean([&] { board::Models::load(path); });
  fuzz::expect_clean([&] { SkinLut::load(path); });
  return 0;
}
