#include "handsight/apps/soak.hpp"

#include <unistd.h>

#include <cstdio>
#include <fstream>

#include "handsight/apps/runner.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"
#include "handsight/core/source.hpp"
#include "handsight/core/sink.hpp"
#include "handsight/io/sinks.hpp"

namespace fs = std::filesystem;

namespace handsight {

double resident_mb() {
  std::ifstream in("/proc/self/statm");
  long long size = 0, resident = 0;
  if (!(in >> size >> resident)) return 0.0;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

int64_t count_lines(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("'" + path.string() + "': cannot be read");
  int64_t n = 0;
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    for (std::streamsize i = 0; i < in.gcount(); ++i) n += buf[i] == '\n';
  }
  return n;
}

std::string source_with_frames(const std::string& spec, int64_t frames) {
  SourceSpec s = SourceSpec::parse(spec);
  if (s.scheme != "sim" || s.options.count("frames")) return spec;
  return spec + (spec.find('?') == std::string::npos ? "?" : "&") + "frames=" + std::to_string(frames);
}

SoakResult run_soak(const AppSpec& spec, SoakOptions opt) {
  if (opt.frames < 1) throw InputError("soak: --frames must be at least 1");
  if (opt.sample_every < 1) throw InputError("soak: the RSS sample interval must be at least 1 frame");
  SoakResult r;
  r.app = spec.name;
  r.source = source_with_frames(opt.source.empty() ? spec.default_source : opt.source, opt.frames);
  r.paced = opt.pace_live;
  const bool temporary = opt.events_path.empty();
  fs::path events = opt.events_path;
  if (temporary)
    events = fs::temp_directory_path() / ("handsight-soak-" + spec.name + "-" + std::to_string(getpid()) + ".jsonl");

  AppRunner runner(spec, {r.source, std::move(opt.config), opt.calibration_file});
  SinkContext sc;
  sc.line_protocol = spec.line_protocol;
  runner.add_sink(std::make_unique<CountingSink>(open_sink("file:" + events.string(), sc), r.events_emitted));

  PipelineOptions po;
  po.max_frames = opt.frames;
  po.progress = opt.progress;
  if (opt.pace_live) {
    po.live_override = 1;
    po.pace_fps = runner.source_info().fps > 0 ? runner.source_info().fps : 30.0;
  } else {
    po.live_override = 0;
  }
  int64_t seen = 0;
  po.on_output = [&](const Frame&, const AppOutput&) {
    if (++seen % opt.sample_every == 0) r.rss_mb.push_back(resident_mb());
  };
  // Closes the file sink (renamed into place) before the lines are counted; a failed run
  // aborts it (the temporary file is deleted) and throws.
  const PipelineStats st = runner.run(po);
  if (seen % opt.sample_every != 0 || r.rss_mb.empty()) r.rss_mb.push_back(resident_mb());
  r.frames = st.frames_processed;
  r.frames_dropped = st.frames_dropped;
  r.source_warnings = st.source_warnings;
  r.source_warnings_by_kind = st.source_warnings_by_kind;
  r.wall_seconds = st.wall_seconds;
  r.fps = st.fps;
  r.events_written = count_lines(events);
  r.events_lost = r.events_emitted - r.events_written;
  r.rss_growth_ratio = r.rss_mb.front() > 0 ? r.rss_mb.back() / r.rss_mb.front() - 1.0 : 0.0;
  if (temporary) {
    std::error_code ec;
    fs::remove(events, ec);
  }
  return r;
}

nlohmann::json SoakResult::to_json() const {
  return {{"app", app},
          {"source", source},
          {"frames", frames},
          {"rss_mb", rss_mb},
          {"rss_growth_ratio", rss_growth_ratio},
          {"events_emitted", events_emitted},
          {"events_written", events_written},
          {"events_lost", events_lost},
          {"frames_dropped", frames_dropped},
          {"paced_live", paced},
          {"source_warnings", source_warnings},
          {"source_warnings_by_kind", source_warnings_by_kind},
          {"wall_seconds", wall_seconds},
          {"fps", fps}};
}

std::string SoakResult::describe() const {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "soak %s on %s: %lld frames in %.1f s (%.1f fps)\n"
                "  rss %.1f MB first sample, %.1f MB last (%zu samples): growth %+.2f %%\n"
                "  events %lld emitted, %lld written, %lld lost\n"
                "  frames dropped %lld%s\n",
                app.c_str(), source.c_str(), static_cast<long long>(frames), wall_seconds, fps,
                rss_mb.empty() ? 0.0 : rss_mb.front(), rss_mb.empty() ? 0.0 : rss_mb.back(), rss_mb.size(),
                100.0 * rss_growth_ratio, static_cast<long long>(events_emitted),
                static_cast<long long>(events_written), static_cast<long long>(events_lost),
                static_cast<long long>(frames_dropped), paced ? " (paced at the source's fps)" : " (not paced)");
  std::string out = buf;
  out += "  source warnings " + std::to_string(source_warnings);
  for (const auto& [k, n] : source_warnings_by_kind) out += " " + k + "=" + std::to_string(n);
  return out + "\n";
}

}  // namespace handsight
