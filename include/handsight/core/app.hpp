#pragma once
// Apps: short compositions of stages that turn frames into events. Each app registers an
// AppSpec in src/apps/registry.cpp (apps/registry.hpp); `handsight run NAME`, `handsight demo`
// and the studio find it there. An app is created with an AppContext — its options, the
// calibration of its source and the control channel — and nothing global.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "handsight/core/config.hpp"
#include "handsight/core/control.hpp"
#include "handsight/core/event.hpp"
#include "handsight/core/frame.hpp"
#include "handsight/core/options.hpp"
#include "handsight/core/sink.hpp"
#include "handsight/core/source.hpp"
#include "handsight/core/stage.hpp"

namespace handsight {

/// What an app produced for one frame.
struct AppOutput {
  std::vector<Event> events;
  cv::Mat annotated;  ///< picture for the annotated video (may be empty)
  void clear() {
    events.clear();
    annotated.release();
  }
};

/// Threading: process() is called from the processing thread only, frames in order.
class App {
 public:
  virtual ~App() = default;
  /// Turns one frame into events. `out` is cleared by the caller. Throws Error on bad
  /// input (e.g. a depth app given colour frames).
  virtual void process(const Frame& frame, AppOutput& out) = 0;
  /// Draws the picture of the frame process() just handled into out.annotated (nothing by
  /// default). The runner calls it after process() and outside its clock, and only when a
  /// picture is asked for (PipelineOptions::pictures), so drawing never costs a run that
  /// shows nothing.
  virtual void annotate(const Frame& frame, AppOutput& out) {}
  /// Called once after the last frame (flush trackers, emit final events).
  virtual void finish(AppOutput& out) {}
  /// Run summary for reports: counts and the like (a JSON object; keys are the app's own).
  /// Accuracy against simulator truth is not the app's business: eval/ scores the events.
  virtual nlohmann::json summary() const { return nlohmann::json::object(); }
  /// The stages in processing order (timed and drawable; see core/stage.hpp).
  virtual std::vector<const Stage*> stages() const { return {}; }
  /// Takes the options its table marks live (OptionSchema::live) from `config` (the whole
  /// configuration: file + overrides) while running. Called on the processing thread between
  /// frames. The whole table is read and checked first, so a bad value throws InputError and
  /// changes nothing. An app whose table marks no key live keeps this default.
  virtual void apply_live_options(const Config& config) {}
};

/// What an app is created with. Ownership: the runner owns the channel and outlives the app.
struct AppContext {
  Config config;                      ///< the app's options (file + --set)
  SourceCalibration calibration;      ///< the source's, or --calibration FILE (may be empty)
  ControlChannel* control = nullptr;  ///< commands from sinks that talk back (never null from the runner)
  /// Serves the control channel on a TCP port of its own (127.0.0.1:PORT, commands only, no
  /// events), owned by the runner; null when the runner offers none.
  std::function<void(int port)> serve_control;
};

struct AppSpec {
  std::string name;
  std::string summary;         ///< one line for --help
  std::string default_source;  ///< e.g. "sim:glove" — used by `handsight demo`
  int demo_frames = 300;
  /// Null while the app is not built yet (run says so).
  std::function<std::unique_ptr<App>(const AppContext&)> create;
  /// The app's options table (every key with default, range and doc): --help-config, the
  /// unknown-key check, the studio's settings page. Null = the app takes no options.
  std::function<std::vector<OptionInfo>()> options;
  /// A text protocol stream sinks speak besides JSON (null = JSON only).
  std::function<std::unique_ptr<LineProtocol>()> line_protocol;
};

}  // namespace handsight
