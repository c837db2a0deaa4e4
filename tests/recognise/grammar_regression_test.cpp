// Inputs the grammar fuzz target (fuzz/grammar.cpp) found: each must be an InputError naming
// the file and the line, never an escaped yaml-cpp exception.
#include <gtest/gtest.h>

#include "handsight/core/error.hpp"
#include "handsight/recognise/grammar.hpp"

namespace handsight::grammar {
namespace {

void expect_input_error(const std::string& text, const std::string& needle) {
  try {
    parse_grammar(text, "g.yaml");
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("g.yaml"), std::string::npos) << e.what();
  }
}

TEST(GrammarRegression, AListAsATopLevelKeyIsAnInputError) {
  // fuzz/grammar.cpp crash-64168935: `? [...]` made kv.first.as<std::string>() throw
  // YAML::TypedBadConversion out of parse_grammar.
  expect_input_error("? [a, b]\n: 1\n", "a key must be a name");
}

TEST(GrammarRegression, AMapAsAGestureKeyIsAnInputError) {
  expect_input_error("gestures:\n  - ? {x: 1}\n    : 2\n", "line 2");
}

}  // namespace
}  // namespace handsight::grammar
