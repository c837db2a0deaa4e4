// Palette files (segment/palette.hpp: the glove's colours, OpenCV FileStorage YAML).
#include "fuzz_util.hpp"
#include "handsight/apps/glove/glove.hpp"
#include "handsight/segment/palette.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = handsight::fuzz::as_file(data, size, ".yml");
  handsight::fuzz::expect_clean([&] { handsight::Palette::load(path); });
  handsight::fuzz::expect_clean([&] { handsight::load_glove_palette(path); });
  return 0;
}
