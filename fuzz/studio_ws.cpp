// The studio's WebSocket messages (studio/studio.hpp: Studio::execute, what every text message
// from a page runs) on a real studio over the view app. Commands that start seconds of work
// by design (the calibrations, library capture) are left out: they are exercised by
// tests/studio; everything else, malformed JSON included, must come back as a reply.
#include <filesystem>
#include <memory>

#include "fuzz_util.hpp"
#include "handsight/studio/studio.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace handsight::studio;
  static std::unique_ptr<Studio> studio = [] {
    StudioOptions o;
    o.server.port = 0;
    o.server.web_root = std::filesystem::path(HANDSIGHT_FUZZ_SOURCE_DIR) / "studio" / "web";
    o.run.app = "view";
    o.run.source = "sim:testpattern?frames=1000000000";
    o.out_dir = std::filesystem::temp_directory_path() / ("handsight-fuzz-studio-" + std::to_string(getpid()));
    return std::make_unique<Studio>(o);
  }();
  const std::string text = handsight::fuzz::text(data, size);
  for (const char* slow : {"calibrat", "capture", "graph_demo", "switch", "record"})
    if (text.find(slow) != std::string::npos) return 0;
  const nlohmann::json reply = studio->execute(text);
  if (!reply.is_object() || !reply.contains("ok")) __builtin_trap();
  return 0;
}
