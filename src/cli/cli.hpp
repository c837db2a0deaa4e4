#pragma once
// The `handsight` program: each module's commands register under the top-level
// subcommands created in main.cpp (src/cli/commands.cpp lists the registrations).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

namespace handsight::cli {

struct Cli {
  CLI::App& root;
  CLI::App* run = nullptr;
  CLI::App* sim = nullptr;
  CLI::App* eval = nullptr;
  CLI::App* bench = nullptr;
  CLI::App* calibrate = nullptr;
  CLI::App* studio = nullptr;
  CLI::App* demo = nullptr;
  int exit_code = 0;  ///< set by a command that fails without throwing
};

void register_all(Cli& cli);

// One function per command group (each in its own file).
void register_run_command(Cli& cli);
void register_demo_command(Cli& cli);
void register_eval_bench_commands(Cli& cli);
void register_sim_commands(Cli& cli);
void register_calibrate_commands(Cli& cli);
void register_geometry_calibrate_commands(Cli& cli);  ///< calibrate camera / stereo (src/cli/calibrate_geometry.cpp)
void register_screen_calibrate_command(Cli& cli);     ///< calibrate screen (src/cli/calibrate_screen.cpp)
void register_calibrate_palette(Cli& cli);            ///< calibrate palette (src/cli/calibrate_palette.cpp)
void register_studio_command(Cli& cli);
void register_glove_commands(Cli& cli);
void register_haptics_commands(Cli& cli);  ///< haptics play (src/cli/haptics_commands.cpp)
void register_mocap_commands(Cli& cli);    ///< mocap tune-skin (src/cli/mocap_commands.cpp)
void register_board_commands(Cli& cli);    ///< board train-skin / train (src/cli/board_commands.cpp)
void register_corners_calibrate_command(Cli& cli);  ///< calibrate corners (src/cli/calibrate_corners.cpp)
void register_gestures_commands(Cli& cli);  ///< gestures train (src/cli/gestures_commands.cpp)
void register_soak_command(Cli& cli);       ///< soak (src/cli/soak_command.cpp)

/// Writes `j` (pretty) to PATH atomically, or does nothing when PATH is empty.
void write_json_output(const std::string& path, const nlohmann::json& j);

}  // namespace handsight::cli
