#pragma once
// Scoring an app's output against simulator truth: one evaluator per app, fed each frame
// (with its Frame.truth) and the events the app produced for it. Apps never score themselves.
// And the demo path: run an app into a folder with its evaluator, and the HTML report.
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "handsight/core/app.hpp"
#include "handsight/core/pipeline.hpp"

namespace handsight {

class AppEvaluator {
 public:
  virtual ~AppEvaluator() = default;
  /// One processed frame and the app's events for it (frames without truth are skipped).
  virtual void add(const Frame& frame, const std::vector<Event>& events) = 0;
  /// The scores so far (a JSON object; empty while nothing was scored).
  virtual nlohmann::json result() const = 0;
};

/// The evaluator of app `name`; null when that app has none.
std::unique_ptr<AppEvaluator> make_app_evaluator(const std::string& name);

struct AppRunResult {
  std::string app;
  std::string source;
  PipelineStats stats;
  nlohmann::json summary;  ///< App::summary() merged with the evaluator's result
  std::string out_dir;     ///< where annotated.avi, events.jsonl, snapshot.png went
  std::string snapshot;    ///< path of a representative annotated frame (PNG), may be empty
  std::string recording;   ///< the app's recording (mocap: OUT/take.bvh), empty when it has none
  int64_t events = 0;
  std::vector<std::string> notes;  ///< extra report lines (e.g. the desk's Table 1, its TUIO / mouse lines)
};

/// Writes OUT/annotated.avi, OUT/events.jsonl and OUT/snapshot.png (the middle frame), scoring
/// the events against the frames' truth when the app has an evaluator. Throws Error when the
/// source or the app fails; partial outputs are removed.
/// `calibration` is --calibration FILE ("" = the source's own); `extra_sinks` get every frame's
/// events too (TUIO, the pointer).
AppRunResult run_app_to_folder(const AppSpec& spec, const std::string& source, int64_t frames,
                               const std::string& out_dir, const Config& config, bool progress,
                               const std::string& calibration = "",
                               std::vector<std::unique_ptr<EventSink>> extra_sinks = {});

/// out/report.html: one section per app (accuracy, speed, per-stage time, snapshot). Atomic write.
void write_report(const std::string& path, const std::vector<AppRunResult>& results);

}  // namespace handsight
