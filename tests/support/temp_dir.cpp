#include "temp_dir.hpp"

#include <unistd.h>

namespace handsight::testing {

std::filesystem::path temp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("handsight_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace handsight::testing
