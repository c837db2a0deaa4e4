// Inputs the grammar fuzz target (fuzz/grammar.cpp) found: each must be an InputError naming
// the file and the line, never an escaped yaml-cpp exception.
#include <gtest/gtest.h>

#include "expect_input_error.hpp"
#include "handsight/core/error.hpp"
#include "handsight/recognise/grammar.hpp"

namespace handsight::grammar {
namespace {

// The grammar text must be refused with an InputError naming the file and `needle`.
void expect_grammar_error(const std::string& text, const std::string& needle) {
  ::expect_input_error([&] { parse_grammar(text, "g.yaml"); }, {needle, "g.yaml"}, text);
}

TEST(GrammarRegression, AListAsATopLevelKeyIsAnInputError) {
  // fuzz/grammar.cpp crash-64168935: `? [...]` made kv.first.as<std::string>() throw
  // YAML::TypedBadConversion out of parse_grammar.
  expect_grammar_error("? [a, b]\n: 1\n", "a key must be a name");
}

TEST(GrammarRegression, AMapAsAGestureKeyIsAnInputError) {
  expect_grammar_error("gestures:\n  - ? {x: 1}\n    : 2\n", "line 2");
}

}  // namespace
}  // namespace handsight::grammar
