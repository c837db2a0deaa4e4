// handsight calibrate ... — each calibration adds its subcommand here.
#include "cli.hpp"

namespace handsight::cli {

void register_calibrate_commands(Cli& cli) {
  cli.calibrate->description("calibrate cameras, stereo rigs, screens and palettes (subcommands below)");
}

}  // namespace handsight::cli
