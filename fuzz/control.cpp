// Control-channel commands (core/control.hpp) as a tcp:PORT client sends them: the glove's
// haptic effects (output/haptics.hpp) and the board's IR switches, through the real apps'
// handlers, plus the haptic command parser alone.
#include <memory>

#include "fuzz_util.hpp"
#include "handsight/apps/registry.hpp"
#include "handsight/apps/runner.hpp"
#include "handsight/output/haptics.hpp"

namespace {
std::unique_ptr<handsight::AppRunner> make(const char* app, const char* source, bool ir) {
  handsight::Config c;
  std::string calibration;
  if (ir) {
    c.set_override("mode", "ir");
    c.set_override("switches", "none");
    calibration = HANDSIGHT_FUZZ_SOURCE_DIR "/fuzz/corpus/screen_files/corners.yml";
  }
  return std::make_unique<handsight::AppRunner>(*handsight::find_app(app),
                                                handsight::RunSetup{source, c, calibration});
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace handsight;
  static auto glove = make("glove", "sim:glove?frames=1", false);
  static auto board = make("board", "sim:board?variant=ir&frames=1", true);
  const std::string line = fuzz::text(data, size);
  glove->control().handle(line);  // never throws: every line gets a reply
  board->control().handle(line);
  fuzz::expect_clean([&] { haptics::parse_haptic_command(line); });
  return 0;
}
