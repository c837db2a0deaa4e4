// handsight sim SCENE --frames N --seed S --out DIR
// Writes the frames as PNG (colour: frame_N.png; stereo: left_N.png + right_N.png; depth:
// frame_N_depth.png (16-bit mm) + frame_N_color.png), truth.jsonl (one JSON per frame)
// and camera.yaml (OpenCV FileStorage, like a real calibration).
#include <cstdio>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "cli.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"
#include "handsight/core/progress.hpp"
#include "handsight/sim/scene.hpp"

namespace fs = std::filesystem;

namespace handsight::cli {

namespace {
void write_png(const fs::path& p, const cv::Mat& m) {
  std::vector<uchar> png;
  if (!cv::imencode(".png", m, png)) throw Error("cannot encode '" + p.string() + "'");
  write_file_atomic(p, std::string(png.begin(), png.end()));
}
}  // namespace

void register_sim_commands(Cli& cli) {
  struct Args {
    std::string scene;
    int64_t frames = 100;
    uint64_t seed = 1;
    int width = 640, height = 480;
    std::string out;
    std::vector<std::string> set;
  };
  auto a = std::make_shared<Args>();
  std::string names;
  for (const auto& s : sim::scenes()) names += "\n  " + s.name + " — " + s.help;
  cli.sim->description("render a synthetic scene with exact ground truth to a folder. Scenes:" + names);
  cli.sim->add_option("scene", a->scene, "scene name")->required();
  cli.sim->add_option("--frames,-n", a->frames, "frames to render")->capture_default_str();
  cli.sim->add_option("--seed", a->seed, "random seed (same seed = byte-identical frames)")->capture_default_str();
  cli.sim->add_option("--width", a->width, "image width")->capture_default_str();
  cli.sim->add_option("--height", a->height, "image height")->capture_default_str();
  cli.sim->add_option("--set", a->set, "scene option KEY=VALUE (repeatable; see the scene list)");
  cli.sim->add_option("--out,-o", a->out, "output folder")->required();
  cli.sim->callback([a] {
    if (a->frames <= 0) throw InputError("--frames must be positive");
    std::string spec = "sim:" + a->scene + "?frames=" + std::to_string(a->frames) + "&seed=" + std::to_string(a->seed) +
                       "&width=" + std::to_string(a->width) + "&height=" + std::to_string(a->height);
    for (const auto& kv : a->set) {
      if (kv.find('=') == std::string::npos) throw InputError("--set '" + kv + "': expected KEY=VALUE");
      spec += "&" + kv;
    }
    const SourceSpec parsed = SourceSpec::parse(spec);
    const auto& info = sim::find_scene(a->scene);
    sim::SceneOptions opt;
    opt.frames = a->frames;
    opt.seed = a->seed;
    opt.size = {a->width, a->height};
    opt.spec = parsed;
    if (a->width < 16 || a->height < 16) throw InputError("--width/--height must be at least 16");
    auto scene = info.create(opt);
    const fs::path out(a->out);
    fs::create_directories(out);
    {
      cv::FileStorage f(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
      f << "scene" << a->scene << "seed" << static_cast<int>(a->seed);
      scene->write_camera(f);
      write_file_atomic(out / "camera.yaml", f.releaseAndGetString());
    }
    std::string truth;
    Progress bar("render " + a->scene, a->frames);
    for (int64_t i = 0; i < a->frames; ++i) {
      Frame f;
      scene->render(i, f);
      char n[32];
      std::snprintf(n, sizeof n, "%06lld", static_cast<long long>(i));
      switch (f.kind) {
        case FrameKind::Color: write_png(out / ("frame_" + std::string(n) + ".png"), f.color); break;
        case FrameKind::Stereo:
          write_png(out / ("left_" + std::string(n) + ".png"), f.color);
          write_png(out / ("right_" + std::string(n) + ".png"), f.right);
          break;
        case FrameKind::Depth:
          write_png(out / ("frame_" + std::string(n) + "_depth.png"), f.depth);
          if (!f.color.empty()) write_png(out / ("frame_" + std::string(n) + "_color.png"), f.color);
          break;
      }
      nlohmann::json t = f.truth;
      t["frame"] = i;
      truth += t.dump() + "\n";
      bar.tick();
    }
    bar.finish();
    write_file_atomic(out / "truth.jsonl", truth);
    std::printf("wrote %lld %s frames of '%s' to %s (truth.jsonl, camera.yaml)\n", static_cast<long long>(a->frames),
                to_string(scene->kind()), a->scene.c_str(), a->out.c_str());
  });
}

}  // namespace handsight::cli
