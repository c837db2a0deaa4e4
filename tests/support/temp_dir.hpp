#pragma once
// A per-process scratch folder for tests that write files.
#include <filesystem>
#include <string>

namespace handsight::testing {

/// TMPDIR/handsight_NAME_PID, created if missing (parallel ctest runs do not share it).
std::filesystem::path temp_dir(const std::string& name);

}  // namespace handsight::testing
