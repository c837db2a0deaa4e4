// The demo path: an app run into a folder with its evaluator, and the HTML report.
#include "handsight/eval/app_eval.hpp"

#include <filesystem>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "handsight/apps/runner.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"
#include "handsight/core/sink.hpp"
#include "handsight/io/sinks.hpp"
#include "handsight/io/video_writer.hpp"

namespace fs = std::filesystem;

namespace handsight {
namespace {

std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '&': o += "&amp;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}
}  // namespace

AppRunResult run_app_to_folder(const AppSpec& spec, const std::string& source, int64_t frames,
                               const std::string& out_dir, const Config& config, bool progress,
                               const std::string& calibration, std::vector<std::unique_ptr<EventSink>> extra_sinks) {
  AppRunResult r;
  r.app = spec.name;
  r.source = source;
  r.out_dir = out_dir;
  // An app that records (mocap's BVH) records the demo run too: OUT/take.bvh.
  Config run_config = config;
  if (spec.options && !run_config.has("record"))
    for (const auto& row : spec.options())
      if (row.key == "record") {
        r.recording = (fs::path(out_dir) / "take.bvh").string();
        run_config.set_override("record", r.recording);
      }
  AppRunner runner(spec, {source, run_config, calibration});
  fs::create_directories(out_dir);
  runner.add_sink(
      std::make_unique<CountingSink>(open_sink("file:" + (fs::path(out_dir) / "events.jsonl").string()), r.events));
  for (auto& s : extra_sinks) runner.add_sink(std::move(s));
  const SourceInfo& info = runner.source_info();
  AnnotatedVideoWriter video(fs::path(out_dir) / "annotated.avi", info.fps > 0 ? info.fps : 30);
  const int64_t n = frames >= 0 ? frames : info.frame_count;
  const int64_t snapshot_at = n > 0 ? n / 2 : 0;
  cv::Mat snapshot;
  std::unique_ptr<AppEvaluator> evaluator = make_app_evaluator(spec.name);
  PipelineOptions opt;
  opt.max_frames = frames;
  opt.progress = progress;
  opt.on_output = [&](const Frame& f, const AppOutput& out) {
    const cv::Mat& pic = out.annotated.empty() ? f.color : out.annotated;
    video.write(pic);
    if (f.index == snapshot_at || snapshot.empty()) snapshot = pic.clone();
    if (evaluator) evaluator->add(f, out.events);
  };
  try {
    r.stats = runner.run(opt);
  } catch (...) {
    video.abort();
    throw;
  }
  video.close();
  r.summary = runner.app().summary();
  if (evaluator) r.summary.update(evaluator->result());
  if (!snapshot.empty()) {
    r.snapshot = (fs::path(out_dir) / "snapshot.png").string();
    std::vector<uchar> png;
    cv::imencode(".png", snapshot, png);
    write_file_atomic(r.snapshot, std::string(png.begin(), png.end()));
  }
  return r;
}

void write_report(const std::string& path, const std::vector<AppRunResult>& results) {
  std::ostringstream h;
  h << "<!doctype html><html><head><meta charset=utf-8><title>Handsight report</title><style>"
       "body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}"
       "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:4px 8px;text-align:left}"
       "img{max-width:640px;border:1px solid #888}section{margin-bottom:2em}"
       "pre{background:#f4f4f4;padding:8px;overflow:auto}</style></head><body>"
       "<h1>Handsight demo report</h1><p>Every app that exists, run on its simulator scene.</p>"
       "<table><tr><th>app</th><th>source</th><th>frames</th><th>fps</th><th>process ms (median / p90)</th>"
       "<th>latency ms (median / p90)</th><th>events</th></tr>";
  for (const auto& r : results) {
    char row[600];
    std::snprintf(row, sizeof row,
                  "<tr><td><a href='#%s'>%s</a></td><td>%s</td><td>%lld</td><td>%.1f</td><td>%.2f / %.2f</td>"
                  "<td>%.2f / %.2f</td><td>%lld</td></tr>",
                  r.app.c_str(), r.app.c_str(), html_escape(r.source).c_str(),
                  static_cast<long long>(r.stats.frames_processed), r.stats.fps, r.stats.process_ms_median,
                  r.stats.process_ms_p90, r.stats.latency_ms_median, r.stats.latency_ms_p90,
                  static_cast<long long>(r.events));
    h << row;
  }
  h << "</table>";
  const fs::path base = fs::path(path).parent_path();
  for (const auto& r : results) {
    h << "<section id='" << r.app << "'><h2>" << r.app << "</h2>";
    h << "<p>" << html_escape(r.stats.describe()) << "</p>";
    if (!r.summary.empty()) {
      h << "<h3>Accuracy and summary</h3><table>";
      for (auto it = r.summary.begin(); it != r.summary.end(); ++it) {
        std::string v = it.value().dump();
        if (it.value().is_number_float()) {  // readable figures: 4 significant digits
          char buf[32];
          std::snprintf(buf, sizeof buf, "%.4g", it.value().get<double>());
          v = buf;
        }
        h << "<tr><td>" << html_escape(it.key()) << "</td><td>" << html_escape(v) << "</td></tr>";
      }
      h << "</table>";
    }
    if (!r.stats.stages.empty()) {
      h << "<h3>Time per stage</h3><table><tr><th>stage</th><th>median ms</th><th>p90 ms</th></tr>";
      for (const auto& st : r.stats.stages) {
        char row[200];
        std::snprintf(row, sizeof row, "<tr><td>%s</td><td>%.3f</td><td>%.3f</td></tr>", html_escape(st.name).c_str(),
                      st.median_ms, st.p90_ms);
        h << row;
      }
      h << "</table>";
    }
    if (!r.notes.empty()) {
      h << "<pre>";
      for (const auto& n : r.notes) h << html_escape(n) << "\n";
      h << "</pre>";
    }
    if (!r.snapshot.empty())
      h << "<p><img src='" << html_escape(fs::relative(r.snapshot, base.empty() ? "." : base).string())
        << "' alt='annotated frame'></p>";
    h << "<p>Files: " << html_escape(fs::relative(r.out_dir, base.empty() ? "." : base).string())
      << "/annotated.avi, events.jsonl";
    if (!r.recording.empty())
      h << ", <a href='" << html_escape(fs::relative(r.recording, base.empty() ? "." : base).string()) << "'>"
        << html_escape(fs::path(r.recording).filename().string()) << "</a> (the recorded motion)";
    h << "</p></section>";
  }
  h << "</body></html>\n";
  write_file_atomic(path, h.str());
}

}  // namespace handsight
