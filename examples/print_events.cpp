// Runs an app on a source and prints its events as JSON lines: the smallest program built
// on an installed libhandsight (examples/CMakeLists.txt: find_package(Handsight)).
//   print_events [SOURCE [APP]]     default: sim:testpattern?frames=5 view
#include <iostream>
#include <string>

#include "handsight/core/app.hpp"
#include "handsight/core/source.hpp"

using namespace handsight;

int main(int argc, char** argv) {
  auto src = open_source(argc > 1 ? argv[1] : "sim:testpattern?frames=5");
  const AppSpec* spec = find_app(argc > 2 ? argv[2] : "view");
  if (!spec || !spec->create) {
    std::cerr << "print_events: no such app built\n";
    return 1;
  }
  auto app = spec->create(Config{});
  Frame frame;
  AppOutput out;
  auto print = [&out] {
    for (const Event& e : out.events) std::cout << to_json_line(e) << "\n";
    out.clear();
  };
  while (src->read(frame)) {
    app->process(frame, out);
    print();
  }
  app->finish(out);
  print();
}
