#include "handsight/apps/runner.hpp"

#include "handsight/core/error.hpp"
#include "handsight/io/sinks.hpp"
#include "handsight/io/sources.hpp"

namespace handsight {

AppRunner::AppRunner(const AppSpec& spec, RunSetup setup) : spec_(spec) {
  if (!spec.create)
    throw InputError("app '" + spec.name + "' is not built yet (see `handsight run --help` for the apps that are)");
  // A misspelt key must not be silently ignored: every key set must be in the app's table.
  check_known_keys(setup.config, spec.options ? spec.options() : std::vector<OptionInfo>{}, spec.name);
  source_ = open_source(setup.source.empty() ? spec.default_source : setup.source);
  info_ = source_->info();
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
  return "Options of " + spec.name + " (config file keys, or --set KEY=VALUE):\n" + format_option_table(rows);
}

}  // namespace handsight
