#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <thread>

#include "handsight/core/error.hpp"
#include "handsight/core/pipeline.hpp"
#include "handsight/core/sink.hpp"
#include "handsight/io/sinks.hpp"

using namespace handsight;
namespace fs = std::filesystem;

namespace {
/// A source of `n` tiny frames; optionally "vanishes" (throws) at frame `fail_at`.
class CountingSource : public Source {
 public:
  CountingSource(int n, bool live, int fail_at = -1) : n_(n), live_(live), fail_at_(fail_at) {}
  bool read(Frame& f) override {
    if (i_ == fail_at_) throw SourceError("camera 7 stopped delivering frames (unplugged?)");
    if (i_ >= n_) return false;
    f = Frame{};
    f.index = i_;
    f.timestamp = i_ / 30.0;
    f.color = cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(i_ % 256));
    ++i_;
    return true;
  }
  SourceInfo info() const override { return {"test", "test", {4, 4}, 30, live_, n_, ""}; }

 private:
  int n_, i_ = 0;
  bool live_;
  int fail_at_;
};

class EchoApp : public App {
 public:
  explicit EchoApp(int sleep_ms = 0, int fail_at = -1) : sleep_ms_(sleep_ms), fail_at_(fail_at) {}
  void process(const Frame& f, AppOutput& out) override {
    if (f.index == fail_at_) throw Error("app failed on purpose");
    if (sleep_ms_) std::this_thread::sleep_for(std::chrono::milliseconds(sleep_ms_));
    out.events.push_back(Event::make(EventType::Frame, "echo", f.index, f.timestamp));
    seen.push_back(f.index);
  }
  void finish(AppOutput& out) override { out.events.push_back(Event::make(EventType::Status, "echo", -1, 0)); }
  std::vector<int64_t> seen;

 private:
  int sleep_ms_, fail_at_;
};

class MemorySink : public EventSink {
 public:
  void write(const FrameEvents& f) override {
    ++frames;
    events.insert(events.end(), f.events.begin(), f.events.end());
  }
  void abort() override { aborted = true; }
  int frames = 0;  ///< write() calls: one per processed frame (+ one for finish's events)
  std::string describe() const override { return "memory"; }
  std::vector<Event> events;
  bool aborted = false;
};
}  // namespace

TEST(Pipeline, FileSourcesLoseNoFrameAndKeepOrder) {
  CountingSource src(200, /*live=*/false);
  EchoApp app(/*sleep_ms=*/0);
  SinkSet sinks;
  auto mem = std::make_unique<MemorySink>();
  auto* m = mem.get();
  sinks.add(std::move(mem));
  PipelineOptions opt;
  opt.progress = false;
  opt.queue_capacity = 2;
  const auto st = run_pipeline(src, app, sinks, opt);
  EXPECT_TRUE(st.error.empty()) << st.error;
  EXPECT_EQ(st.frames_processed, 200);
  EXPECT_EQ(st.frames_dropped, 0);
  ASSERT_EQ(m->events.size(), 201u);  // 200 frames + the finish() event
  for (int i = 0; i < 200; ++i) EXPECT_EQ(m->events[i].frame, i);
  EXPECT_EQ(m->events.back().type, EventType::Status);
}

TEST(Pipeline, LiveSourcesDropOldestWhenProcessingIsSlow) {
  CountingSource src(60, /*live=*/true);
  EchoApp app(/*sleep_ms=*/5);  // the source delivers instantly: processing is the bottleneck
  SinkSet sinks;
  PipelineOptions opt;
  opt.progress = false;
  opt.queue_capacity = 2;
  const auto st = run_pipeline(src, app, sinks, opt);
  EXPECT_TRUE(st.error.empty());
  EXPECT_EQ(st.frames_read, 60);
  EXPECT_GT(st.frames_dropped, 0);
  EXPECT_EQ(st.frames_processed + st.frames_dropped, 60);
  // What was processed is in order, and the newest frame always gets through.
  for (size_t i = 1; i < app.seen.size(); ++i) EXPECT_LT(app.seen[i - 1], app.seen[i]);
  EXPECT_EQ(app.seen.back(), 59);
}

TEST(Pipeline, MaxFramesStopsEarly) {
  CountingSource src(100, false);
  EchoApp app;
  SinkSet sinks;
  PipelineOptions opt;
  opt.progress = false;
  opt.max_frames = 10;
  const auto st = run_pipeline(src, app, sinks, opt);
  EXPECT_EQ(st.frames_processed, 10);
}

TEST(Pipeline, ASourceThatVanishesMidRunIsReportedNotCrashed) {
  CountingSource src(100, true, /*fail_at=*/25);
  EchoApp app;
  SinkSet sinks;
  PipelineOptions opt;
  opt.progress = false;
  const auto st = run_pipeline(src, app, sinks, opt);
  EXPECT_NE(st.error.find("stopped delivering frames"), std::string::npos) << st.error;
  EXPECT_LE(st.frames_processed, 25);
}

TEST(Pipeline, AnAppErrorStopsTheRunCleanly) {
  CountingSource src(1000, false);
  EchoApp app(0, /*fail_at=*/5);
  SinkSet sinks;
  PipelineOptions opt;
  opt.progress = false;
  opt.queue_capacity = 1;
  const auto st = run_pipeline(src, app, sinks, opt);  // must not hang on the full queue
  EXPECT_NE(st.error.find("app failed on purpose"), std::string::npos);
  EXPECT_LT(st.frames_read, 1000);
}

TEST(Pipeline, AFailedRunLeavesNoEventsFileLookingComplete) {
  const fs::path dir = fs::temp_directory_path() / "handsight_pipeline_test";
  fs::remove_all(dir);
  CountingSource src(100, false, /*fail_at=*/10);
  EchoApp app;
  SinkSet sinks;
  sinks.add(open_sink("file:" + (dir / "events.jsonl").string()));
  PipelineOptions opt;
  opt.progress = false;
  const auto st = run_pipeline(src, app, sinks, opt);
  ASSERT_FALSE(st.error.empty());
  sinks.abort();
  EXPECT_FALSE(fs::exists(dir / "events.jsonl"));
  size_t leftovers = 0;
  for (const auto& e : fs::directory_iterator(dir)) (void)e, ++leftovers;
  EXPECT_EQ(leftovers, 0u);
  fs::remove_all(dir);
}
