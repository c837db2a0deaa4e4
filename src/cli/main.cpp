// handsight — hand, fingertip and head input from ordinary cameras.
#include <cstdio>

#include "cli.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/log.hpp"

int main(int argc, char** argv) {
  CLI::App root{
      "handsight — turns ordinary cameras (webcam, stereo pair, depth camera, IR sensor) into hand,\n"
      "fingertip and head input. Every app runs on the built-in synthetic camera (sim:SCENE), so\n"
      "nothing needs hardware to try.\n"};
  root.name("handsight");
  root.require_subcommand(1);
  std::string log_level = "warn";
  root.add_option("--log", log_level, "log level: trace, debug, info, warn, error, off")->capture_default_str();

  handsight::cli::Cli cli{root};
  cli.run = root.add_subcommand("run", "run an app on a source: handsight run APP --source SRC");
  cli.sim = root.add_subcommand("sim", "render a synthetic scene with ground truth to a folder");
  cli.eval = root.add_subcommand("eval", "measure accuracy against ground truth (writes --json OUT)");
  cli.bench = root.add_subcommand("bench", "measure speed side by side with the seed's algorithm and plain OpenCV");
  cli.calibrate = root.add_subcommand("calibrate", "calibrate cameras, stereo rigs, screens and palettes");
  cli.studio = root.add_subcommand("studio", "serve the local web studio on 127.0.0.1");
  cli.demo = root.add_subcommand("demo", "run every app on its simulator scene; writes out/ and out/report.html");
  for (auto* c : {cli.sim, cli.eval, cli.bench, cli.calibrate}) c->require_subcommand(0, 1);
  root.parse_complete_callback([&] {
    try {
      handsight::init_logging(log_level);
    } catch (const handsight::Error& e) {
      throw CLI::ValidationError("--log", e.what());
    }
  });
  handsight::cli::register_all(cli);

  try {
    root.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return root.exit(e);
  } catch (const handsight::Error& e) {
    std::fprintf(stderr, "handsight: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "handsight: unexpected error: %s\n", e.what());
    return 1;
  }
  return cli.exit_code;
}
