#pragma once
// Runs one app on one source into a folder: the shared path behind `handsight run ... --out`,
// `handsight demo` and the report.
#include <string>

#include <nlohmann/json.hpp>

#include "handsight/core/app.hpp"
#include "handsight/core/pipeline.hpp"

namespace handsight {

struct AppRunResult {
  std::string app;
  std::string source;
  PipelineStats stats;
  nlohmann::json summary;    ///< App::summary()
  std::string out_dir;       ///< where annotated.avi, events.jsonl, snapshot.png went
  std::string snapshot;      ///< path of a representative annotated frame (PNG), may be empty
  int64_t events = 0;
};

/// Writes OUT/annotated.avi, OUT/events.jsonl and OUT/snapshot.png (the middle frame).
/// Throws Error when the source or the app fails; partial outputs are removed.
AppRunResult run_app_to_folder(const AppSpec& spec, const std::string& source, int64_t frames,
                               const std::string& out_dir, const Config& config, bool progress);

/// out/report.html: one section per app (accuracy, speed, snapshot). Atomic write.
void write_report(const std::string& path, const std::vector<AppRunResult>& results);

}  // namespace handsight
