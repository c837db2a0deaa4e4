#pragma once
// Shared by the libFuzzer targets (fuzz/*.cpp, `make fuzz`): the input as a string or as a
// file for the parsers that take a path, and the rule every target keeps — a parser may throw
// the project's Error (a clear message), anything else (a crash, a foreign exception, a
// sanitizer report) is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "handsight/core/error.hpp"

namespace handsight::fuzz {

inline std::string text(const uint8_t* data, size_t size) { return std::string(reinterpret_cast<const char*>(data), size); }

/// The input written to one file per process and extension (reused by every run).
inline std::string as_file(const uint8_t* data, size_t size, const std::string& ext) {
  const auto p = std::filesystem::temp_directory_path() / ("handsight-fuzz-" + std::to_string(getpid()) + ext);
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), size);
  return p.string();
}

/// Runs f; the project's own errors are the expected answer to bad input.
template <class F>
void expect_clean(F&& f) {
  try {
    f();
  } catch (const handsight::Error&) {
  }
}

}  // namespace handsight::fuzz
