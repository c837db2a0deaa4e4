#include "handsight/core/pipeline.hpp"

#include <atomic>
#include <chrono>
#include <deque>
#include <limits>
#include <mutex>
#include <thread>

#include "handsight/core/error.hpp"
#include "handsight/core/log.hpp"
#include "handsight/core/progress.hpp"
#include "handsight/core/queue.hpp"
#include "handsight/core/sink.hpp"
#include "handsight/core/stats.hpp"

namespace handsight {
namespace {
using Clock = std::chrono::steady_clock;

/// Sequence number of the item that carries everything left (the end of the run).
constexpr int64_t kEndSeq = std::numeric_limits<int64_t>::max();

struct Captured {
  Frame frame;
  Clock::time_point captured_at;
  int64_t seq = 0;  ///< capture order, from 0 (frame.index is the source's own numbering)
};
struct Processed {
  Frame frame;
  AppOutput out;
  Clock::time_point captured_at;
  double process_ms = 0;
  int64_t seq = 0;
};

/// Source warnings on their way from the capture thread to the output thread. They travel
/// beside the frames, not in them: a live run's queue drops frames, never warnings.
class WarningMailbox {
 public:
  /// `seq`: the capture sequence number of the frame read with them (kEndSeq: at the end).
  void post(int64_t seq, std::vector<SourceWarning> ws) {
    if (ws.empty()) return;
    std::lock_guard<std::mutex> lk(m_);
    for (auto& w : ws) q_.push_back({seq, std::move(w)});
  }
  /// The warnings raised with frames up to `seq`, oldest first.
  std::vector<SourceWarning> take_until(int64_t seq) {
    std::lock_guard<std::mutex> lk(m_);
    std::vector<SourceWarning> out;
    while (!q_.empty() && q_.front().first <= seq) {
      out.push_back(std::move(q_.front().second));
      q_.pop_front();
    }
    return out;
  }

 private:
  std::mutex m_;
  std::deque<std::pair<int64_t, SourceWarning>> q_;
};

/// Counts `ws` in `tally`; the ones the rate limit lets through are logged and appended to
/// `events` as `warning` events of frame `frame` at time `t`.
void report_warnings(std::vector<SourceWarning> ws, WarningTally& tally, const WarningRateLimit& limit,
                     const std::string& source, int64_t frame, double t, std::vector<Event>& events) {
  for (auto& w : ws) {
    if (!tally.count(w.kind)) continue;
    const int64_t n = tally.of(w.kind);
    // The message names the source already (the rule for every error and warning).
    if (n <= limit.first)
      spdlog::warn("{} [{}]", w.message, w.kind);
    else  // past the limit: one line in `every`, saying how many there were
      spdlog::warn("{} [{}, {} so far; logging 1 in {}]", w.message, w.kind, n, limit.every);
    Event e = Event::make(EventType::Warning, "source", frame, t);
    e.label = w.kind;
    e.data = {{"kind", w.kind}, {"message", std::move(w.message)}, {"source", source}, {"source_frame", w.frame},
              {"count", n}};
    events.push_back(std::move(e));
  }
}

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
          {"source_warnings", source_warnings},
          {"source_warnings_by_kind", source_warnings_by_kind},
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
  std::string out = buf;
  // Always there, 0 included: an unattended run's summary says it met no fault.
  out += "; source warnings " + std::to_string(source_warnings);
  if (!source_warnings_by_kind.empty()) {
    std::string kinds;
    for (const auto& [k, n] : source_warnings_by_kind) kinds += (kinds.empty() ? "" : ", ") + k + " " + std::to_string(n);
    out += " (" + kinds + ")";
  }
  return out;
}

PipelineStats run_pipeline(Source& source, App& app, SinkSet& sinks, const PipelineOptions& opt) {
  const SourceInfo info = source.info();
  const bool live = opt.live_override >= 0 ? opt.live_override == 1 : info.live;
  BoundedQueue<Captured> captured(opt.queue_capacity, live ? OverflowPolicy::DropOldest : OverflowPolicy::Block);
  BoundedQueue<Processed> processed(opt.queue_capacity, OverflowPolicy::Block);
  ErrorSlot error;
  std::atomic<bool> stop{false};
  std::atomic<int64_t> frames_read{0};
  WarningMailbox mailbox;
  const auto t0 = Clock::now();
  // spdlog's default logger is made before the threads start, not by whichever logs first:
  // the threads then plainly see it made (spdlog's own lazy start is uninstrumented code, which
  // ThreadSanitizer cannot see synchronise).
  spdlog::default_logger_raw();
  // A source waiting for a camera to come back must let the run end.
  source.set_interrupt([&] { return stop.load() || (opt.cancel && opt.cancel->load()); });

  std::thread capture([&] {
    try {
      while (!stop && !(opt.cancel && *opt.cancel) && (opt.max_frames < 0 || frames_read < opt.max_frames)) {
        if (opt.pace_fps > 0)
          std::this_thread::sleep_until(t0 + std::chrono::duration_cast<Clock::duration>(
                                                 std::chrono::duration<double>(frames_read / opt.pace_fps)));
        Captured c;
        c.seq = frames_read;
        bool got = false;
        try {
          got = source.read(c.frame);
        } catch (...) {
          mailbox.post(kEndSeq, source.take_warnings());  // what it survived before it failed
          throw;
        }
        mailbox.post(got ? c.seq : kEndSeq, source.take_warnings());
        if (!got) break;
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
        p.seq = c->seq;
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
        last.seq = kEndSeq;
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
  WarningTally tally(opt.warning_limit);
  Progress bar("frames", opt.max_frames >= 0 ? opt.max_frames : info.frame_count, opt.progress);
  try {
    while (auto p = processed.pop()) {
      if (error.failed()) continue;
      frame_events.frame = p->frame.index;
      frame_events.t = p->frame.index >= 0 ? p->frame.timestamp : 0.0;
      frame_events.events.clear();
      // The source's warnings first: they happened at or before this frame's capture.
      report_warnings(mailbox.take_until(p->seq), tally, opt.warning_limit, info.spec, frame_events.frame,
                      frame_events.t, frame_events.events);
      for (auto& e : p->out.events) frame_events.events.push_back(std::move(e));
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
    if (!error.failed()) {
      // Warnings raised at the end (a truncated video) when no block was left to carry them.
      FrameEvents tail;
      report_warnings(mailbox.take_until(kEndSeq), tally, opt.warning_limit, info.spec, -1, 0.0, tail.events);
      if (!tail.events.empty()) sinks.write(tail);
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
  source.set_interrupt({});  // the predicate refers to this call's locals
  bar.finish();
  // A failed run's unwritten warnings still count: the summary is the whole truth.
  for (const auto& w : mailbox.take_until(kEndSeq)) tally.count(w.kind);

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
  st.source_warnings = tally.total();
  st.source_warnings_by_kind = tally.by_kind();
  return st;
}

}  // namespace handsight
