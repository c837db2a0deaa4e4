#pragma once
// The soak: one app run for many frames through the same AppRunner as `handsight run`, its
// events into a file sink, memory sampled as it goes, every event counted twice (as the app
// emits it and as the file holds it), so a leak or a lost event shows as a number
// (`handsight soak APP --frames N`).
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "handsight/core/app.hpp"
#include "handsight/core/config.hpp"

namespace handsight {

struct SoakOptions {
  int64_t frames = 100000;            ///< frames to run (a sim: source is given frames=N)
  std::string source;                 ///< empty = the app's default (simulator) source
  Config config;                      ///< --set values
  std::string calibration_file;       ///< --calibration FILE (the desk's screen, the board's corners)
  std::filesystem::path events_path;  ///< the file sink's path; empty = a temporary file, removed after
  int64_t sample_every = 10000;       ///< RSS sampled after every this many frames, and at the end
  bool pace_live = false;  ///< read at the source's fps and drop the oldest frames when the app is slower
  bool progress = true;    ///< progress bar on stderr
};

struct SoakResult {
  std::string app, source;
  int64_t frames = 0;           ///< frames processed
  std::vector<double> rss_mb;   ///< resident memory samples (MB)
  double rss_growth_ratio = 0;  ///< last sample / first sample - 1
  int64_t events_emitted = 0;   ///< events the app handed to the sink
  int64_t events_written = 0;   ///< lines in the closed event file (read back)
  int64_t events_lost = 0;      ///< emitted - written
  int64_t frames_dropped = 0;   ///< dropped under --pace live (0 without pacing)
  bool paced = false;
  double wall_seconds = 0, fps = 0;
  int64_t source_warnings = 0;  ///< faults the source survived (PipelineStats::source_warnings)
  std::map<std::string, int64_t> source_warnings_by_kind;
  nlohmann::json to_json() const;
  std::string describe() const;  ///< a few lines for people
};

/// Runs the soak. Throws what AppRunner throws (InputError, SourceError, Error).
SoakResult run_soak(const AppSpec& spec, SoakOptions opt);

/// Resident set size of this process in MB (/proc/self/statm); 0 where unreadable.
double resident_mb();

/// The number of newline-terminated lines in a file (a missing file is InputError).
int64_t count_lines(const std::filesystem::path& path);

/// `spec` with frames=N for a sim: source that names none (so the scene runs N frames);
/// other sources unchanged.
std::string source_with_frames(const std::string& spec, int64_t frames);

}  // namespace handsight
