#include "cli_path.hpp"

const char* handsight_test_cli_path() { return HANDSIGHT_CLI_PATH; }
