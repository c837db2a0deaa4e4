#pragma once
// The checkout the build was configured from, for tests that read the source tree itself
// (docs/, src/). A function rather than a macro in each test, for the reason given in
// cli_path.hpp: test objects stay free of the checkout's absolute path.
const char* handsight_test_source_dir();

#include <string>

/// `relative` (a path inside the checkout, e.g. "fuzz/corpus/calibration/x.yaml") made absolute.
std::string handsight_test_source_path(const std::string& relative);
