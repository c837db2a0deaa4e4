// The gestures app's visual grammar (recognise/grammar.hpp, yaml-cpp).
#include "fuzz_util.hpp"
#include "handsight/recognise/grammar.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  handsight::fuzz::expect_clean([&] { handsight::grammar::parse_grammar(handsight::fuzz::text(data, size), "fuzz"); });
  return 0;
}
