// handsight calibrate ... — each calibration adds its subcommand here.
#include "cli.hpp"

namespace handsight::cli {

void register_calibrate_commands(Cli& cli) {
  cli.calibrate->description("calibrate cameras, stereo rigs, screens and palettes (subcommands below)");
  register_geometry_calibrate_commands(cli);
  register_screen_calibrate_command(cli);
  register_calibrate_palette(cli);
  register_corners_calibrate_command(cli);
}

}  // namespace handsight::cli
