// The desk's graph file (apps/desk/graph.hpp: --graph FILE.json).
#include "fuzz_util.hpp"
#include "handsight/apps/desk/graph.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace handsight;
  const std::string path = fuzz::as_file(data, size, ".json");
  graph::SpringOptions o;
  fuzz::expect_clean([&] { graph::load_graph(path, cv::Size(1280, 800), o); });
  return 0;
}
