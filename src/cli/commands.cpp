#include <filesystem>

#include "cli.hpp"
#include "handsight/core/fs.hpp"

namespace handsight::cli {

void register_all(Cli& cli) {
  register_run_command(cli);
  register_demo_command(cli);
  register_eval_bench_commands(cli);
  register_sim_commands(cli);
  register_calibrate_commands(cli);
  register_studio_command(cli);
  register_glove_commands(cli);
  register_haptics_commands(cli);
  register_mocap_commands(cli);
  register_board_commands(cli);
  register_gestures_commands(cli);
  register_soak_command(cli);
}

void write_json_output(const std::string& path, const nlohmann::json& j) {
  if (path.empty()) return;
  write_file_atomic(path, j.dump(2) + "\n");
}

}  // namespace handsight::cli
