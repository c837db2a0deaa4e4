// handsight sim NAME --frames N --seed S --out DIR (the simulator issue fills this in).
#include <cstdio>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "cli.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"
#include "handsight/core/progress.hpp"
#include "handsight/core/source.hpp"

namespace fs = std::filesystem;

namespace handsight::cli {

void register_sim_commands(Cli& cli) {
  struct Args {
    std::string scene;
    int64_t frames = 100;
    uint64_t seed = 1;
    std::string out;
  };
  auto a = std::make_shared<Args>();
  cli.sim->add_option("scene", a->scene, "scene name")->required();
  cli.sim->add_option("--frames,-n", a->frames, "frames to render")->capture_default_str();
  cli.sim->add_option("--seed", a->seed, "random seed")->capture_default_str();
  cli.sim->add_option("--out,-o", a->out, "output folder")->required();
  cli.sim->callback([a] {
    if (a->frames <= 0) throw InputError("--frames must be positive");
    auto src = open_source("sim:" + a->scene + "?frames=" + std::to_string(a->frames) + "&seed=" + std::to_string(a->seed));
    fs::create_directories(a->out);
    std::string truth;
    Frame f;
    Progress bar("render", a->frames);
    while (src->read(f)) {
      char name[64];
      std::snprintf(name, sizeof name, "frame_%06lld.png", static_cast<long long>(f.index));
      std::vector<uchar> png;
      cv::imencode(".png", f.color, png);
      write_file_atomic(fs::path(a->out) / name, std::string(png.begin(), png.end()));
      truth += f.truth.dump() + "\n";
      bar.tick();
    }
    bar.finish();
    write_file_atomic(fs::path(a->out) / "truth.jsonl", truth);
    std::printf("wrote %lld frames to %s\n", static_cast<long long>(a->frames), a->out.c_str());
  });
}

}  // namespace handsight::cli
