#include "handsight/core/pipeline.hpp"

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "handsight/core/error.hpp"
#include "handsight/core/progress.hpp"
#include "handsight/core/queue.hpp"
#include "handsight/core/sink.hpp"
#include "handsight/core/stats.hpp"

namespace handsight {
namespace {
using Clock = std::chrono::steady_clock;

struct Captured {
  Frame frame;
  Clock::time_point captured_at;
};
struct Processed {
  Frame frame;
  AppOutput out;
  Clock::time_point captured_at;
  double process_ms = 0;
};

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

/// First error wins; later stages just stop.
class ErrorSlot {
 public:
  void set(const std::string& msg) {
    std::lock_guard<std::mutex> lk(m_);
    if (msg_.empty()) msg_ = msg;
    failed_ = true;
  }
  bool failed() const { return failed_; }
  std::string get() const {
    std::lock_guard<std::mutex> lk(m_);
    return msg_;
  }

 private:
  mutable std::mutex m_;
  std::string msg_;
  std::atomic<bool> failed_{false};
};
}  // namespace

nlohmann::json PipelineStats::to_json() const {
  return {{"frames_read", frames_read},
          {"frames_processed", frames_processed},
          {"frames_dropped", frames_dropped},
          {"wall_seconds", wall_seconds},
          {"fps", fps},
          {"process_ms", {{"median", process_ms_median}, {"p90", process_ms_p90}}},
          {"latency_ms", {{"median", latency_ms_median}, {"p90", latency_ms_p90}, {"max", latency_ms_max}}},
          {"stages", stages_json()},
          {"error", error}};
}

nlohmann::json PipelineStats::stages_json() const {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& s : stages)
    a.push_back({{"name", s.name}, {"calls", s.calls}, {"median_ms", s.median_ms}, {"p90_ms", s.p90_ms}});
  return a;
}

std::string PipelineStats::describe() const {
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "%lld frames processed (%lld read, %lld dropped) in %.2f s = %.1f fps; "
                "process %.2f ms median / %.2f ms p90; latency %.2f ms median / %.2f ms p90 / "
                "%.2f ms max",
                static_cast<long long>(frames_processed), static_cast<long long>(frames_read),
                static_cast<long long>(frames_dropped), wall_seconds, fps, process_ms_median, process_ms_p90,
                latency_ms_median, latency_ms_p90, latency_ms_max);
  return buf;
}

PipelineStats run_pipeline(Source& source, App& app, SinkSet& sinks, const PipelineOptions& opt) {
  const SourceInfo info = source.info();
  const bool live = opt.live_override >= 0 ? opt.live_override == 1 : info.live;
  BoundedQueue<Captured> captured(opt.queue_capacity, live ? OverflowPolicy::DropOldest : OverflowPolicy::Block);
  BoundedQueue<Processed> processed(opt.queue_capacity, OverflowPolicy::Block);
  ErrorSlot error;
  std::atomic<bool> stop{false};
  std::atomic<int64_t> frames_read{0};
  const auto t0 = Clock::now();

  std::thread capture([&] {
    try {
      while (!stop && !(opt.cancel && *opt.cancel) && (opt.max_frames < 0 || frames_read < opt.max_frames)) {
        if (opt.pace_fps > 0)
          std::this_thread::sleep_until(t0 + std::chrono::duration_cast<Clock::duration>(
                                                 std::chrono::duration<double>(frames_read / opt.pace_fps)));
        Captured c;
        if (!source.read(c.frame)) break;
        c.captured_at = Clock::now();
        ++frames_read;
        if (!captured.push(std::move(c))) break;
      }
    } catch (const std::exception& e) {
      error.set(std::string("source ") + info.spec + ": " + e.what());
    }
    captured.close();
  });

  Reservoir process_ms;  // bounded: a week-long run must not grow with its frames
  std::thread process([&] {
    try {
      while (auto c = captured.pop()) {
        if (error.failed()) continue;  // drain
        Processed p;
        p.captured_at = c->captured_at;
        const auto a = Clock::now();
        app.process(c->frame, p.out);
        p.process_ms = ms_between(a, Clock::now());
        if (opt.pictures) app.annotate(c->frame, p.out);
        if (opt.on_processed) opt.on_processed(c->frame, p.out);
        p.frame = std::move(c->frame);
        if (!processed.push(std::move(p))) break;
      }
      if (!error.failed()) {
        Processed last;
        last.frame.index = -1;
        app.finish(last.out);
        last.captured_at = Clock::now();
        if (!last.out.events.empty()) processed.push(std::move(last));
      }
    } catch (const std::exception& e) {
      error.set(std::string("processing: ") + e.what());
      stop = true;
      captured.close();  // unblock the capture thread
    }
    processed.close();
  });

  PipelineStats st;
  Reservoir latency;
  FrameEvents frame_events;
  Progress bar("frames", opt.max_frames >= 0 ? opt.max_frames : info.frame_count, opt.progress);
  try {
    while (auto p = processed.pop()) {
      if (error.failed()) continue;
      frame_events.frame = p->frame.index;
      frame_events.t = p->frame.index >= 0 ? p->frame.timestamp : 0.0;
      frame_events.events = std::move(p->out.events);
      sinks.write(frame_events);
      p->out.events = std::move(frame_events.events);  // on_output still sees them
      if (p->frame.index >= 0) {
        if (opt.on_output) opt.on_output(p->frame, p->out);
        latency.add(ms_between(p->captured_at, Clock::now()));
        process_ms.add(p->process_ms);
        ++st.frames_processed;
        bar.update(st.frames_processed);
      }
    }
    sinks.flush();
  } catch (const std::exception& e) {
    error.set(std::string("output: ") + e.what());
    stop = true;
    captured.close();
    processed.close();
  }
  capture.join();
  process.join();
  bar.finish();

  st.frames_read = frames_read;
  st.frames_dropped = captured.dropped();
  st.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  st.fps = st.wall_seconds > 0 ? st.frames_processed / st.wall_seconds : 0;
  st.process_ms_median = median(process_ms.values());
  st.process_ms_p90 = quantile(process_ms.values(), 0.9);
  st.latency_ms_median = median(latency.values());
  st.latency_ms_p90 = quantile(latency.values(), 0.9);
  st.latency_ms_max = latency.max();
  st.error = error.get();
  st.stages = stage_times(app.stages());
  return st;
}

}  // namespace handsight
