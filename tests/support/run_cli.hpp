#pragma once
// Runs the built `handsight` program as a user would, for the tests that check the CLI.
#include <string>

namespace handsight::testing {

struct CliResult {
  int code = -1;    ///< exit status; -1 when it did not exit normally
  std::string out;  ///< stdout + stderr
};

/// `handsight ARGS 2>&1` through the shell (so ARGS may hold quotes and redirections).
CliResult run_cli(const std::string& args);

}  // namespace handsight::testing
