#pragma once
// The shape of every bad-input test: the call must throw an InputError whose message names what
// a user needs to mend it (the file, the key, the reason). Header-only: the support library
// does not link GoogleTest.
#include <gtest/gtest.h>

#include <initializer_list>
#include <string>

#include "handsight/core/error.hpp"

/// Fails the test unless `f()` throws an InputError whose message contains each of `words`
/// (`context` names the case in a loop's failure). Any other exception fails the test too.
template <class F>
void expect_input_error(F&& f, std::initializer_list<std::string> words, const std::string& context = "") {
  try {
    f();
    ADD_FAILURE() << "no error" << (context.empty() ? "" : ": ") << context;
  } catch (const handsight::InputError& e) {
    const std::string what = e.what();
    for (const std::string& w : words)
      EXPECT_NE(what.find(w), std::string::npos) << "'" << w << "' is not in: " << what << (context.empty() ? "" : " (") << context
                                                 << (context.empty() ? "" : ")");
  }
}
