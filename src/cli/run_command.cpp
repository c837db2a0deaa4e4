// handsight run APP --source SRC [--events SINK]... [--tuio [HOST:PORT]] [--mouse BACKEND] [--video OUT.avi]
// [--frames N]
#include <csignal>
#include <cstdio>

#include "cli.hpp"
#include "handsight/apps/registry.hpp"
#include "handsight/apps/runner.hpp"
#include "handsight/core/app.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/pipeline.hpp"
#include "handsight/io/sinks.hpp"
#include "handsight/io/sources.hpp"
#include "handsight/io/video_writer.hpp"
#include "handsight/output/pointer.hpp"
#include "handsight/output/tuio.hpp"

namespace handsight::cli {

namespace {
struct RunArgs {
  std::string app;
  std::string source;
  std::vector<std::string> events;
  bool tuio_given = false;
  std::string tuio;   ///< HOST:PORT; empty = 127.0.0.1:3333
  std::string mouse;  ///< x11, x11:DISPLAY, uinput[:WxH]; empty = none
  std::string video;
  std::string record;
  std::string config;
  std::vector<std::string> set;
  int64_t frames = -1;
  bool quiet = false;
  bool live = false, not_live = false;
  bool help_config = false;
  std::string calibration;
  std::string graph;     ///< desk: the graph to draw (--set graph=FILE)
  std::string mode;      ///< board: mono | stereo | ir (--set mode=...)
  std::string switches;  ///< board: the IR glove's switches (--set switches=...)
};

std::string app_list() {
  std::string s;
  for (const auto& a : app_specs()) s += "\n  " + a.name + (a.create ? "" : " (not built yet)") + " — " + a.summary;
  return s;
}

void run(const RunArgs& a, Cli& cli) {
  const AppSpec* spec = find_app(a.app);
  if (!spec) throw InputError("unknown app '" + a.app + "'; apps:" + app_list());
  if (a.help_config) {
    std::fputs(app_config_help(*spec).c_str(), stdout);
    return;
  }
  Config config = a.config.empty() ? Config() : Config::load(a.config);
  for (const auto& kv : a.set) config.set_override(kv);
  if (!a.graph.empty()) {
    if (a.app != "desk") throw InputError("--graph is the desk app's graph drawing (handsight run desk --graph FILE)");
    config.set_override("graph", a.graph);
  }
  if (!a.mode.empty() || !a.switches.empty()) {
    if (a.app != "board") throw InputError("--mode and --switches are the board app's (handsight run board --mode ir)");
    if (!a.mode.empty()) config.set_override("mode", a.mode);
    if (!a.switches.empty()) config.set_override("switches", a.switches);
  }
  if (!a.record.empty()) {
    // --record FILE is the app's `record` option (apps that can record declare it).
    bool has = false;
    if (spec->options)
      for (const auto& row : spec->options()) has = has || row.key == "record";
    if (!has) throw InputError("app '" + a.app + "' has no recording (--record); see --help-config");
    config.set_override("record", a.record);
  }
  AppRunner runner(*spec, {a.source, std::move(config), a.calibration});
  for (const auto& s : a.events.empty() ? std::vector<std::string>{"stdout"} : a.events)
    std::fprintf(stderr, "handsight: events -> %s\n", runner.add_sink(s).describe().c_str());
  if (a.tuio_given)
    std::fprintf(stderr, "handsight: tuio -> %s\n", runner.add_sink(make_tuio_sink(a.tuio)).describe().c_str());
  if (!a.mouse.empty())
    std::fprintf(stderr, "handsight: mouse -> %s\n", runner.add_sink(make_pointer_sink(a.mouse)).describe().c_str());
  const SourceInfo& info = runner.source_info();
  std::unique_ptr<AnnotatedVideoWriter> video;
  if (!a.video.empty()) video = std::make_unique<AnnotatedVideoWriter>(a.video, info.fps);
  PipelineOptions opt;
  opt.max_frames = a.frames;
  opt.progress = !a.quiet;
  opt.pictures = !a.video.empty();  // annotation only when a picture is asked for
  if (a.live) opt.live_override = 1;
  if (a.not_live) opt.live_override = 0;
  if (video)
    opt.on_output = [&](const Frame& f, const AppOutput& out) {
      video->write(out.annotated.empty() ? f.color : out.annotated);
    };
  std::fprintf(stderr, "handsight: %s on %s (%s%s)\n", spec->name.c_str(), info.spec.c_str(), info.kind.c_str(),
               info.details.empty() ? "" : (", " + info.details).c_str());
  PipelineStats st;
  try {
    st = runner.run(opt);
  } catch (...) {
    if (video) video->abort();
    throw;
  }
  if (video) video->close();
  std::fprintf(stderr, "handsight: %s\n", st.describe().c_str());
  const auto summary = runner.app().summary();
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
  auto* tuio = c->add_option("--tuio", args->tuio,
                             "send touches as TUIO 1.1 /tuio/2Dcur over OSC/UDP to HOST:PORT (default 127.0.0.1:3333)")
                   ->expected(0, 1);
  c->add_option("--mouse", args->mouse,
                "drive the real pointer with touches, pointing and clicks: x11 ($DISPLAY), x11:DISPLAY, uinput, "
                "uinput:WxH");
  c->add_option("--video", args->video, "write the annotated video here (.avi)");
  c->add_option("--record", args->record,
                "record the app's motion to FILE when the run ends (mocap: a BVH file), written atomically");
  c->add_option("--frames,-n", args->frames, "stop after N frames (default: until the source ends)");
  c->add_option("--config,-c", args->config, "app config file (OpenCV FileStorage YAML)");
  c->add_option("--set", args->set, "override a config key: --set KEY=VALUE (repeatable)");
  c->add_option("--calibration", args->calibration,
                "camera or stereo calibration (OpenCV YAML, e.g. from `handsight calibrate stereo`); "
                "overrides the source's own (the simulator's)");
  c->add_option("--graph", args->graph,
                "desk: interactive graph drawing (seed 003 §5) on this graph JSON; the final layout goes to "
                "NAME.layout.json beside it (--set graph_out=FILE)");
  c->add_option("--mode", args->mode, "board: mono (one camera), stereo (acts on touch) or ir (LED glove)");
  c->add_option("--switches", args->switches,
                "board --mode ir: the glove's switches: sim, none or an evdev device /dev/input/eventN");
  c->add_flag("--help-config", args->help_config,
              "list the app's options (key, type, default, range, meaning) and exit");
  c->add_flag("--quiet,-q", args->quiet, "no progress bar");
  c->add_flag("--live", args->live, "treat the source as live (drop the oldest frames when behind)");
  c->add_flag("--no-live", args->not_live, "never drop frames, even from a camera");
  c->callback([args, tuio, &cli] {
    args->tuio_given = tuio->count() > 0;
    run(*args, cli);
  });
}

}  // namespace handsight::cli
