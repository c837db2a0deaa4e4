#pragma once
// Runs the built `handsight` program with arguments (through the shell, stderr joined to
// stdout) for end-to-end tests: exit code and everything it printed.
#include <sys/wait.h>

#include <cstdio>
#include <string>

struct CliResult {
  int code;
  std::string out;
};

inline CliResult run_cli(const std::string& args) {
  const std::string cmd = std::string(HANDSIGHT_CLI) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return {-1, "popen failed"};
  std::string out;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int status = pclose(p);
  return {WEXITSTATUS(status), out};
}
