// handsight soak APP --frames N [--source SRC] [--calibration FILE] [--set K=V]... [--pace live] [--events-file PATH] [--json OUT]
#include <cstdio>

#include "cli.hpp"
#include "handsight/apps/registry.hpp"
#include "handsight/apps/soak.hpp"
#include "handsight/core/error.hpp"

namespace handsight::cli {

namespace {
struct SoakArgs {
  std::string app;
  int64_t frames = 100000;
  std::string source;
  std::vector<std::string> set;
  std::string config;
  std::string calibration;
  std::string pace = "none";
  std::string events_file;
  int64_t sample_every = 10000;
  std::string json;
  bool quiet = false;
};

void soak(const SoakArgs& a) {
  const AppSpec* spec = find_app(a.app);
  if (!spec || !spec->create) throw InputError("soak: unknown or unbuilt app '" + a.app + "'");
  if (a.pace != "none" && a.pace != "live") throw InputError("soak: --pace is none or live, got '" + a.pace + "'");
  SoakOptions o;
  o.frames = a.frames;
  o.source = a.source;
  o.config = a.config.empty() ? Config() : Config::load(a.config);
  for (const auto& kv : a.set) o.config.set_override(kv);
  o.calibration_file = a.calibration;
  o.events_path = a.events_file;
  o.sample_every = a.sample_every;
  o.pace_live = a.pace == "live";
  o.progress = !a.quiet;
  const SoakResult r = run_soak(*spec, std::move(o));
  std::fputs(r.describe().c_str(), stdout);
  write_json_output(a.json, r.to_json());
}
}  // namespace

void register_soak_command(Cli& cli) {
  auto a = std::make_shared<SoakArgs>();
  auto* c = cli.root.add_subcommand(
      "soak", "run an app for many frames into a file sink: memory growth, events lost, frames dropped");
  c->add_option("app", a->app, "app name (glove, desk, board, mocap, gestures, view)")->required();
  c->add_option("--frames,-n", a->frames, "frames to run (a sim: source is given frames=N)")->capture_default_str();
  c->add_option("--source,-s", a->source, "source string (default: the app's simulator scene, as in `run`)");
  c->add_option("--config,-c", a->config, "app config file (OpenCV FileStorage YAML)");
  c->add_option("--calibration", a->calibration,
                "calibration file as in `run` (desk: its screen.yml, board: its corners.yml; "
                "handsight calibrate screen|corners makes them)");
  c->add_option("--set", a->set, "override a config key: --set KEY=VALUE (repeatable)");
  c->add_option("--pace", a->pace,
                "none (default: never drop a frame) or live (read at the source's fps, drop the oldest frames "
                "when the app is slower, count them)")
      ->capture_default_str();
  c->add_option("--events-file", a->events_file, "keep the event file here (default: a temporary file, removed)");
  c->add_option("--sample-every", a->sample_every, "sample the resident memory every N frames")
      ->capture_default_str();
  c->add_option("--json", a->json, "write the figures here (frames, rss_mb, rss_growth_ratio, events_written, "
                                   "events_lost, frames_dropped), atomically");
  c->add_flag("--quiet,-q", a->quiet, "no progress bar");
  c->callback([a] { soak(*a); });
}

}  // namespace handsight::cli
