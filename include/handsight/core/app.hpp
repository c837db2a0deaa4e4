#pragma once
// Apps: short compositions of stages that turn frames into events. Each app registers an
// AppSpec in src/apps/registry.cpp; `handsight run NAME`, `handsight demo` and the studio
// find it there.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "handsight/core/config.hpp"
#include "handsight/core/event.hpp"
#include "handsight/core/frame.hpp"

namespace handsight {

/// What an app produced for one frame.
struct AppOutput {
  std::vector<Event> events;
  std::vector<std::string> text_lines;  ///< raw protocol lines (sent to sinks' write_text)
  cv::Mat annotated;                    ///< picture for the annotated video (may be empty)
  void clear() {
    events.clear();
    text_lines.clear();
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
  /// Called once after the last frame (flush trackers, emit final events).
  virtual void finish(AppOutput& out) {}
  /// Run summary for reports: accuracy against simulator truth when frames carried it,
  /// counts, ... (a JSON object; keys are the app's own).
  virtual nlohmann::json summary() const { return nlohmann::json::object(); }
};

struct AppSpec {
  std::string name;
  std::string summary;         ///< one line for --help
  std::string default_source;  ///< e.g. "sim:glove" — used by `handsight demo`
  int demo_frames = 300;
  /// Null while the app is not built yet (run says so).
  std::function<std::unique_ptr<App>(const Config&)> create;
};

const std::vector<AppSpec>& app_specs();
/// nullptr when there is no app of that name.
const AppSpec* find_app(const std::string& name);

}  // namespace handsight
