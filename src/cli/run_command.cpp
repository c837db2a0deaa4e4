// handsight run APP --source SRC [--events SINK]... [--video OUT.avi] [--frames N]
#include <csignal>
#include <cstdio>

#include "cli.hpp"
#include "handsight/core/app.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/pipeline.hpp"
#include "handsight/io/sink.hpp"
#include "handsight/io/video_writer.hpp"

namespace handsight::cli {

namespace {
struct RunArgs {
  std::string app;
  std::string source;
  std::vector<std::string> events;
  std::string video;
  std::string config;
  std::vector<std::string> set;
  int64_t frames = -1;
  bool quiet = false;
  bool live = false, not_live = false;
};

std::string app_list() {
  std::string s;
  for (const auto& a : app_specs())
    s += "\n  " + a.name + (a.create ? "" : " (not built yet)") + " — " + a.summary;
  return s;
}

void run(const RunArgs& a, Cli& cli) {
  const AppSpec* spec = find_app(a.app);
  if (!spec) throw InputError("unknown app '" + a.app + "'; apps:" + app_list());
  if (!spec->create)
    throw InputError("app '" + a.app + "' is not built yet (see `handsight run --help` for the apps that are)");
  Config config = a.config.empty() ? Config() : Config::load(a.config);
  for (const auto& kv : a.set) config.set_override(kv);
  const std::string source = a.source.empty() ? spec->default_source : a.source;
  auto src = open_source(source);
  auto app = spec->create(config);
  SinkSet sinks;
  for (const auto& s : a.events.empty() ? std::vector<std::string>{"stdout"} : a.events) {
    sinks.add(open_sink(s));
    std::fprintf(stderr, "handsight: events -> %s\n", sinks.sinks().back()->describe().c_str());
  }
  std::unique_ptr<AnnotatedVideoWriter> video;
  if (!a.video.empty()) video = std::make_unique<AnnotatedVideoWriter>(a.video, src->info().fps);
  PipelineOptions opt;
  opt.max_frames = a.frames;
  opt.progress = !a.quiet;
  if (a.live) opt.live_override = 1;
  if (a.not_live) opt.live_override = 0;
  if (video)
    opt.on_output = [&](const Frame& f, const AppOutput& out) {
      video->write(out.annotated.empty() ? f.color : out.annotated);
    };
  const SourceInfo info = src->info();
  std::fprintf(stderr, "handsight: %s on %s (%s%s)\n", spec->name.c_str(), info.spec.c_str(), info.kind.c_str(),
               info.details.empty() ? "" : (", " + info.details).c_str());
  PipelineStats st = run_pipeline(*src, *app, sinks, opt);
  if (!st.error.empty()) {
    sinks.abort();
    if (video) video->abort();
    throw Error(st.error);
  }
  sinks.close();
  if (video) video->close();
  std::fprintf(stderr, "handsight: %s\n", st.describe().c_str());
  const auto summary = app->summary();
  if (!summary.empty()) std::fprintf(stderr, "handsight: summary %s\n", summary.dump().c_str());
}
}  // namespace

void register_run_command(Cli& cli) {
  auto args = std::make_shared<RunArgs>();
  auto* c = cli.run;
  c->description("run an app on a source; events go to stdout unless --events says otherwise. Apps:" + app_list());
  c->add_option("app", args->app, "app name (view, glove, mocap, board, desk, gestures)")->required();
  c->add_option("--source,-s", args->source,
                "source string: camera:N, video:PATH, images:DIR, stereo:L,R, depth:DIR, sim:SCENE "
                "(default: the app's simulator scene)");
  c->add_option("--events,-e", args->events, "event sink, repeatable: stdout, file:PATH, tcp:PORT");
  c->add_option("--video", args->video, "write the annotated video here (.avi)");
  c->add_option("--frames,-n", args->frames, "stop after N frames (default: until the source ends)");
  c->add_option("--config,-c", args->config, "app config file (OpenCV FileStorage YAML)");
  c->add_option("--set", args->set, "override a config key: --set KEY=VALUE (repeatable)");
  c->add_flag("--quiet,-q", args->quiet, "no progress bar");
  c->add_flag("--live", args->live, "treat the source as live (drop the oldest frames when behind)");
  c->add_flag("--no-live", args->not_live, "never drop frames, even from a camera");
  c->callback([args, &cli] { run(*args, cli); });
}

}  // namespace handsight::cli
