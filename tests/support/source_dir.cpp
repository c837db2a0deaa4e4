#include "source_dir.hpp"

const char* handsight_test_source_dir() { return HANDSIGHT_TEST_SOURCE_DIR; }

std::string handsight_test_source_path(const std::string& relative) {
  return std::string(HANDSIGHT_TEST_SOURCE_DIR) + "/" + relative;
}
