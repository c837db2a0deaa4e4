// Glove pose libraries (recognise/pose_library.hpp): YAML or JSON, chosen by the extension.
#include "fuzz_util.hpp"
#include "handsight/recognise/pose_library.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const bool json = size > 0 && data[0] == '{';
  const std::string path = handsight::fuzz::as_file(data, size, json ? ".json" : ".yml");
  handsight::fuzz::expect_clean([&] { handsight::PoseLibrary::load(path); });
  return 0;
}
