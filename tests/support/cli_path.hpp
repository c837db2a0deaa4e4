#pragma once
// Force-included into every test: HANDSIGHT_CLI names the built `handsight` program.
// It is a function call rather than a string literal so that the test objects do not
// depend on the build folder's absolute path (ccache hits across clones).
const char* handsight_test_cli_path();
