#pragma once
// capture -> process -> output on three threads joined by bounded queues.
// Live sources use DropOldest between capture and process (stay current, count drops);
// files and the simulator use Block (never drop a frame).
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "handsight/core/app.hpp"
#include "handsight/core/sink.hpp"
#include "handsight/core/source.hpp"
#include "handsight/core/stage.hpp"

namespace handsight {

struct PipelineOptions {
  int64_t max_frames = -1;    ///< stop after this many frames (-1 = until the source ends)
  size_t queue_capacity = 4;  ///< per queue
  int live_override = -1;     ///< -1: from the source; 0: treat as file; 1: treat as live
  bool progress = true;       ///< progress bar on stderr (when it is a terminal)
  /// Ask the app for its picture each frame (App::annotate, untimed): an annotated video, the
  /// demo's snapshot, the studio's view. Off, the run does only the app's own work.
  bool pictures = true;
  /// > 0: the capture thread reads no faster than this many frames a second (a file or the
  /// simulator paced like a camera; with live_override = 1 a slow app then drops frames).
  double pace_fps = 0;
  /// Called on the output thread for each processed frame (annotated video, snapshots).
  std::function<void(const Frame&, const AppOutput&)> on_output;
  /// Called on the processing thread right after App::process, before the frame moves on: the
  /// one place a stage's last-frame state may be read (Stage::draw_debug), since the next
  /// process() call overwrites it. May change `out` (the studio swaps in a stage's picture).
  std::function<void(const Frame&, AppOutput&)> on_processed;
  /// Set from another thread to end the run early: no frame is read after it is seen, the
  /// frames in flight are finished and the sinks closed as at the source's end (the studio
  /// switching app or source). Borrowed; must outlive the run.
  const std::atomic<bool>* cancel = nullptr;
  /// How many source warnings of each kind become a log line and a `warning` event (the
  /// counts in PipelineStats stay exact): a camera flapping all week must not fill a disk.
  WarningRateLimit warning_limit;
};

struct PipelineStats {
  int64_t frames_read = 0;
  int64_t frames_processed = 0;
  int64_t frames_dropped = 0;  ///< dropped between capture and processing (live only)
  double wall_seconds = 0;
  double fps = 0;                                                        ///< processed frames per wall second
  double process_ms_median = 0, process_ms_p90 = 0;                      ///< App::process time
  double latency_ms_median = 0, latency_ms_p90 = 0, latency_ms_max = 0;  ///< capture→output
  std::vector<StageTime> stages;  ///< the app's stages (App::stages), time per call
  std::string error;              ///< non-empty when a stage failed (the run stopped there)
  /// Faults the source survived (Source::take_warnings), all of them, rate limit or not.
  int64_t source_warnings = 0;
  std::map<std::string, int64_t> source_warnings_by_kind;
  nlohmann::json to_json() const;
  nlohmann::json stages_json() const;
  std::string describe() const;
};

/// Runs until the source ends, max_frames is reached, or a stage throws (the error is
/// recorded in stats.error and the other stages stop cleanly; sinks are closed).
/// Each source warning becomes a `warning` event (app "source", label = its kind, data:
/// kind, message, source, source_frame, count) among the events of the first frame written
/// at or after the frame it was raised with (a dropped frame's warnings ride on the next;
/// those raised at the end go out in a last block, frame -1), and a spdlog warning.
PipelineStats run_pipeline(Source& source, App& app, SinkSet& sinks, const PipelineOptions& opt);

}  // namespace handsight
