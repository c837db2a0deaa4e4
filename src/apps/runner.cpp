#include "handsight/apps/runner.hpp"

#include "handsight/core/error.hpp"
#include "handsight/io/sinks.hpp"
#include "handsight/io/sources.hpp"

namespace handsight {

namespace {
/// The config's `camera: {NAME: VALUE, ...}` map (what the studio's Settings page saves) set on
/// the source's controls. Throws InputError naming the file and the control.
void apply_source_controls(const Config& config, Source& source) {
  const cv::FileNode n = config.node(kSourceControlsKey);
  if (n.empty()) {
    if (config.has(kSourceControlsKey))
      throw InputError(std::string(kSourceControlsKey) + " is a map {CONTROL: VALUE} in a config file, not a --set value");
    return;
  }
  const std::string where = "config '" + config.path() + "': " + kSourceControlsKey;
  if (!n.isMap()) throw InputError(where + " must be a map {CONTROL: VALUE}");
  for (const auto& c : n) {
    if (!c.isReal() && !c.isInt()) throw InputError(where + "." + c.name() + " must be a number");
    try {
      source.set_control(c.name(), static_cast<double>(c));
    } catch (const Error& e) {
      throw InputError(where + ": " + e.what());
    }
  }
}
}  // namespace

AppRunner::AppRunner(const AppSpec& spec, RunSetup setup) : spec_(spec) {
  if (!spec.create)
    throw InputError("app '" + spec.name + "' is not built yet (see `handsight run --help` for the apps that are)");
  // A misspelt key must not be silently ignored: every key set must be in the app's table (or
  // be the source's controls, below).
  std::vector<OptionInfo> rows = spec.options ? spec.options() : std::vector<OptionInfo>{};
  rows.push_back({kSourceControlsKey, "map", "", "", "", "the source's controls", "runner", false});
  check_known_keys(setup.config, rows, spec.name);
  source_ = open_source(setup.source.empty() ? spec.default_source : setup.source);
  info_ = source_->info();
  apply_source_controls(setup.config, *source_);
  AppContext ctx;
  ctx.config = std::move(setup.config);
  ctx.calibration =
      setup.calibration_file.empty() ? info_.calibration : SourceCalibration::load(setup.calibration_file);
  ctx.control = &control_;
  ctx.serve_control = [this](int port) {
    if (port < 1 || port > 65535) throw InputError("control port must be in [1, 65535], got " + std::to_string(port));
    control_servers_.push_back(std::make_unique<ControlServer>(static_cast<unsigned short>(port), control_));
  };
  app_ = spec.create(ctx);
}

AppRunner::~AppRunner() {
  // Servers first: their threads may call into the app's handlers.
  control_servers_.clear();
  sinks_.abort();
}

EventSink& AppRunner::add_sink(const std::string& spec) {
  SinkContext sc;
  sc.control = &control_;
  sc.line_protocol = spec_.line_protocol;
  return add_sink(open_sink(spec, sc));
}

EventSink& AppRunner::add_sink(std::unique_ptr<EventSink> sink) {
  sinks_.add(std::move(sink));
  return *sinks_.sinks().back();
}

PipelineStats AppRunner::run(const PipelineOptions& opt) {
  PipelineStats st = run_pipeline(*source_, *app_, sinks_, opt);
  if (!st.error.empty()) {
    sinks_.abort();
    throw Error(spec_.name + " on " + info_.spec + ": " + st.error);
  }
  sinks_.close();
  return st;
}

std::string app_config_help(const AppSpec& spec) {
  const auto rows = spec.options ? spec.options() : std::vector<OptionInfo>{};
  if (rows.empty()) return spec.name + " takes no options.\n";
  return "Options of " + spec.name + " (config file keys, or --set KEY=VALUE; [live]: the studio changes it without a restart):\n" +
         format_option_table(rows) + "A config file may also hold " + kSourceControlsKey +
         ": {CONTROL: VALUE, ...}, set on the source's controls when it opens (sim: exposure, gain, white_balance).\n";
}

}  // namespace handsight
