#pragma once
// What the io fault tests share (issue 17): an app that records what each frame brought and
// the real pipeline run into memory, every frame kept.
#include <atomic>
#include <string>
#include <vector>

#include "fault_source.hpp"
#include "handsight/core/pipeline.hpp"
#include "handsight/core/sink.hpp"

namespace handsight::testing {

/// Records what each frame brought: index, time, size, picture number, depth value.
class RecordingApp : public App {
 public:
  struct Seen {
    int64_t index;
    double t;
    cv::Size size;
    int64_t picture;   ///< numbered_picture's number (-1 for others)
    int64_t right = -1;  ///< the right view's number (stereo)
    int depth = -1;    ///< depth at (0, 0)
  };
  void process(const Frame& f, AppOutput& out) override {
    Seen s{f.index, f.timestamp, f.size(), picture_number(f.color)};
    if (!f.right.empty()) s.right = picture_number(f.right);
    if (!f.depth.empty()) s.depth = f.depth.at<uint16_t>(0, 0);
    seen.push_back(s);
    out.events.push_back(Event::make(EventType::Frame, "recording", f.index, f.timestamp));
  }
  std::vector<Seen> seen;
};

struct Run {
  std::vector<Event> events;
  PipelineStats stats;
  std::vector<Event> warnings(const std::string& kind = "") const {
    std::vector<Event> out;
    for (const auto& e : events)
      if (e.type == EventType::Warning && (kind.empty() || e.label == kind)) out.push_back(e);
    return out;
  }
  int64_t count(const std::string& kind) const {
    const auto it = stats.source_warnings_by_kind.find(kind);
    return it == stats.source_warnings_by_kind.end() ? 0 : it->second;
  }
};

class MemorySink : public EventSink {
 public:
  explicit MemorySink(std::vector<Event>& events) : events_(events) {}
  void write(const FrameEvents& f) override { events_.insert(events_.end(), f.events.begin(), f.events.end()); }
  std::string describe() const override { return "memory"; }

 private:
  std::vector<Event>& events_;
};

/// The real pipeline with every frame kept (Block queues), as a file run is.
inline Run run(Source& src, App& app, const std::atomic<bool>* cancel = nullptr) {
  Run r;
  SinkSet sinks;
  sinks.add(std::make_unique<MemorySink>(r.events));
  PipelineOptions opt;
  opt.progress = false;
  opt.live_override = 0;
  opt.cancel = cancel;
  r.stats = run_pipeline(src, app, sinks, opt);
  return r;
}

}  // namespace handsight::testing
