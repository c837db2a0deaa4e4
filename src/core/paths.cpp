#include "handsight/core/paths.hpp"

#include <cstdlib>

namespace fs = std::filesystem;

namespace handsight {

// HANDSIGHT_BUILD_SOURCE_DIR is defined for this file only, so no other object depends on
// the checkout's absolute path (compiler-cache hits across clones).
fs::path source_dir() { return fs::path(HANDSIGHT_BUILD_SOURCE_DIR); }

std::string resolve_data_path(const std::string& path) {
  if (path.empty() || fs::path(path).is_absolute() || fs::exists(path)) return path;
  if (const char* data = std::getenv("HANDSIGHT_DATA")) {
    const fs::path p = fs::path(data) / path;
    if (fs::exists(p)) return p.string();
  }
  const fs::path in_tree = source_dir() / path;
  return fs::exists(in_tree) ? in_tree.string() : path;
}

std::string opencv_sample_data_dir() {
  if (const char* env = std::getenv("HANDSIGHT_OPENCV_DATA")) return env;
  return "/usr/share/doc/opencv-doc/examples/data";
}

}  // namespace handsight
