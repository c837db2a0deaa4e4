// Strings a user types: source strings (core/source.hpp), TUIO targets HOST:PORT
// (output/tuio.hpp) and the glove's "i j angle" identifier text (recognise/pose_identifier.hpp).
#include <sstream>

#include "fuzz_util.hpp"
#include "handsight/core/source.hpp"
#include "handsight/output/tuio.hpp"
#include "handsight/recognise/pose_identifier.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace handsight;
  const std::string s = fuzz::text(data, size);
  fuzz::expect_clean([&] {
    const SourceSpec spec = SourceSpec::parse(s);
    for (const auto& kv : spec.options) fuzz::expect_clean([&] { spec.option_number(kv.first, 0); });
  });
  fuzz::expect_clean([&] { parse_tuio_target(s); });
  std::vector<std::string> lines;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  fuzz::expect_clean([&] { parse_identifier_text(lines, 8); });
  return 0;
}
