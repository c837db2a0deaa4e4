#pragma once
// Runs one app on one source: opens the source, makes the app's context (options checked
// against its table, the source's calibration or --calibration FILE, the control channel),
// opens the sinks with that channel and the app's wire protocol, and runs the pipeline. The
// one path behind `handsight run`, `handsight demo`, the studio and library users.
// Ownership: the runner owns the source, the app, the sinks, the control channel and any
// control servers, and outlives the app it created.
#include <memory>
#include <string>
#include <vector>

#include "handsight/core/app.hpp"
#include "handsight/core/pipeline.hpp"

namespace handsight {

class ControlServer;

/// The config key holding the source's controls, `camera: {exposure: 1.5, gain: 6}`: set on
/// the source (Source::set_control) when the runner opens it. The studio's Settings page saves it.
inline constexpr const char* kSourceControlsKey = "camera";

struct RunSetup {
  std::string source;            ///< empty = the app's default source
  Config config;                 ///< file + --set
  std::string calibration_file;  ///< overrides the source's calibration when set
};

class AppRunner {
 public:
  /// Throws InputError for an unknown/unbuilt app, an unknown or out-of-range option, a bad
  /// source string or calibration file; SourceError when the source cannot be opened.
  AppRunner(const AppSpec& spec, RunSetup setup);
  ~AppRunner();
  AppRunner(const AppRunner&) = delete;
  AppRunner& operator=(const AppRunner&) = delete;

  /// Opens a sink by its string (stdout, file:PATH, tcp:PORT) with the run's control channel
  /// and the app's protocol. Throws InputError / SinkError.
  EventSink& add_sink(const std::string& spec);
  /// Adds a sink the caller made.
  EventSink& add_sink(std::unique_ptr<EventSink> sink);
  /// Runs to the end (or opt.max_frames). On failure the sinks are aborted and Error is thrown
  /// naming the app and source; on success they are closed.
  PipelineStats run(const PipelineOptions& opt);

  const AppSpec& spec() const { return spec_; }
  Source& source() { return *source_; }
  const SourceInfo& source_info() const { return info_; }
  App& app() { return *app_; }
  ControlChannel& control() { return control_; }
  const SinkSet& sinks() const { return sinks_; }

 private:
  const AppSpec& spec_;
  ControlChannel control_;
  std::vector<std::unique_ptr<ControlServer>> control_servers_;  ///< commands-only ports (haptic_port, ...)
  std::unique_ptr<Source> source_;
  SourceInfo info_;
  std::unique_ptr<App> app_;
  SinkSet sinks_;
};

/// The app's options table as text (`handsight run APP --help-config`).
std::string app_config_help(const AppSpec& spec);

}  // namespace handsight
