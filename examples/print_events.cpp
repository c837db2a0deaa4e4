// Runs an app on a source and prints its events as JSON lines: the smallest program built
// on an installed libhandsight (examples/CMakeLists.txt: find_package(Handsight)).
//   print_events [SOURCE [APP]]     default: sim:testpattern?frames=5 view
#include <iostream>

#include "handsight/apps/registry.hpp"
#include "handsight/apps/runner.hpp"
#include "handsight/core/error.hpp"

int main(int argc, char** argv) {
  using namespace handsight;
  try {
    const AppSpec* spec = find_app(argc > 2 ? argv[2] : "view");
    if (!spec) throw InputError("no such app");
    AppRunner runner(*spec, {.source = argc > 1 ? argv[1] : "sim:testpattern?frames=5"});
    runner.add_sink("stdout");  // or file:PATH, tcp:PORT, or your own EventSink
    PipelineOptions options;
    options.progress = false;
    runner.run(options);
  } catch (const Error& e) {
    std::cerr << "print_events: " << e.what() << "\n";
    return 1;
  }
}
