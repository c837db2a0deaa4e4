#include "source_dir.hpp"

const char* handsight_test_source_dir() { return HANDSIGHT_TEST_SOURCE_DIR; }
