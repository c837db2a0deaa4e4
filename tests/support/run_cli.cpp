#include "run_cli.hpp"

#include <sys/wait.h>

#include <array>
#include <cstdio>

#include "cli_path.hpp"

namespace handsight::testing {

CliResult run_cli(const std::string& args) {
  CliResult r;
  FILE* p = ::popen((std::string(handsight_test_cli_path()) + " " + args + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  while (const size_t n = std::fread(buf.data(), 1, buf.size(), p)) r.out.append(buf.data(), n);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace handsight::testing
