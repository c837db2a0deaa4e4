// Seed 004's depth text matrices (io/file_sources.hpp: depth:DIR?format=text).
#include "fuzz_util.hpp"
#include "handsight/io/file_sources.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  handsight::fuzz::expect_clean([&] { handsight::parse_depth_text(handsight::fuzz::text(data, size), "fuzz"); });
  return 0;
}
