// Source warnings through the pipeline (issue 17): events, counts, rate limit, interruption.
#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <thread>

#include "handsight/core/error.hpp"
#include "handsight/core/pipeline.hpp"
#include "handsight/core/sink.hpp"
#include "handsight/core/source_warning.hpp"

using namespace handsight;

namespace {
/// `n` frames; raises warnings of `kind` with the reads listed in `warn_at` (read number →
/// how many), and `at_end` more with the read that finds the end.
class WarningSource : public Source {
 public:
  WarningSource(int n, std::map<int, int> warn_at, int at_end = 0, bool live = false)
      : n_(n), warn_at_(std::move(warn_at)), at_end_(at_end), live_(live) {}
  bool read(Frame& f) override {
    if (i_ >= n_) {
      for (int k = 0; k < at_end_; ++k) buf_.add("video_truncated", "test: ended early", i_);
      at_end_ = 0;
      return false;
    }
    if (auto it = warn_at_.find(i_); it != warn_at_.end())
      for (int k = 0; k < it->second; ++k) buf_.add("depth_frame_missing", "test: frame gone before " + std::to_string(i_), i_);
    f = Frame{};
    f.index = i_;
    f.timestamp = i_ / 30.0;
    f.color = cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(i_ % 256));
    ++i_;
    return true;
  }
  SourceInfo info() const override { return {"test:warnings", "test", {4, 4}, 30, live_, n_, "", {}}; }
  std::vector<SourceWarning> take_warnings() override { return buf_.take(); }

 private:
  int n_, i_ = 0;
  std::map<int, int> warn_at_;
  int at_end_;
  bool live_;
  SourceWarningBuffer buf_;
};

class NullApp : public App {
 public:
  explicit NullApp(int sleep_ms = 0) : sleep_ms_(sleep_ms) {}
  void process(const Frame& f, AppOutput& out) override {
    if (sleep_ms_) std::this_thread::sleep_for(std::chrono::milliseconds(sleep_ms_));
    out.events.push_back(Event::make(EventType::Frame, "null", f.index, f.timestamp));
    if (on_frame) on_frame(f);
  }
  std::function<void(const Frame&)> on_frame;

 private:
  int sleep_ms_;
};

class FramesSink : public EventSink {
 public:
  explicit FramesSink(std::vector<FrameEvents>& frames) : frames_(frames) {}
  void write(const FrameEvents& f) override { frames_.push_back(f); }
  std::string describe() const override { return "frames"; }

 private:
  std::vector<FrameEvents>& frames_;
};

/// A run's summary and every block its sink received.
struct Run {
  std::vector<FrameEvents> frames;
  PipelineStats stats;
  std::vector<Event> warnings() const {
    std::vector<Event> out;
    for (const auto& f : frames)
      for (const auto& e : f.events)
        if (e.type == EventType::Warning) out.push_back(e);
    return out;
  }
};

Run run(Source& src, App& app, PipelineOptions opt = {}) {
  Run r;
  SinkSet sinks;
  sinks.add(std::make_unique<FramesSink>(r.frames));
  opt.progress = false;
  r.stats = run_pipeline(src, app, sinks, opt);
  return r;
}
}  // namespace

TEST(SourceWarningBuffer, KeepsOrderAndCountsWhatDidNotFit) {
  SourceWarningBuffer b(3);
  for (int i = 0; i < 5; ++i) b.add("stalled", "m" + std::to_string(i), i);
  const auto w = b.take();
  ASSERT_EQ(w.size(), 4u);  // three kept, then one saying two were lost
  EXPECT_EQ(w[0].message, "m0");
  EXPECT_EQ(w[2].frame, 2);
  EXPECT_EQ(w[3].kind, "warnings_lost");
  EXPECT_NE(w[3].message.find("2 more"), std::string::npos) << w[3].message;
  EXPECT_TRUE(b.empty());
  EXPECT_TRUE(b.take().empty());
}

TEST(WarningTally, ReportsTheFirstThenEveryNthAndCountsAll) {
  WarningTally t({3, 10});
  int reported = 0;
  for (int i = 0; i < 45; ++i) reported += t.count("camera_lost");
  EXPECT_EQ(reported, 3 + 4);  // 1-3, then 13, 23, 33, 43
  EXPECT_TRUE(t.count("stalled"));  // each kind has its own allowance
  EXPECT_EQ(t.of("camera_lost"), 45);
  EXPECT_EQ(t.of("stalled"), 1);
  EXPECT_EQ(t.of("never"), 0);
  EXPECT_EQ(t.total(), 46);
}

TEST(SourceWarnings, BecomeWarningEventsOfTheirFrameAndAreCounted) {
  WarningSource src(20, {{5, 1}, {12, 2}});
  NullApp app;
  const auto r = run(src, app);
  EXPECT_TRUE(r.stats.error.empty()) << r.stats.error;
  EXPECT_EQ(r.stats.frames_processed, 20);
  EXPECT_EQ(r.stats.source_warnings, 3);
  EXPECT_EQ(r.stats.source_warnings_by_kind.at("depth_frame_missing"), 3);
  const auto w = r.warnings();
  ASSERT_EQ(w.size(), 3u);
  EXPECT_EQ(w[0].frame, 5);  // with the frame read with it (files drop nothing)
  EXPECT_EQ(w[1].frame, 12);
  EXPECT_EQ(w[0].label, "depth_frame_missing");
  EXPECT_EQ(w[0].app, "source");
  EXPECT_EQ(w[0].data.at("kind"), "depth_frame_missing");
  EXPECT_EQ(w[0].data.at("source"), "test:warnings");
  EXPECT_EQ(w[0].data.at("source_frame"), 5);
  EXPECT_EQ(w[2].data.at("count"), 3);
  EXPECT_NE(w[0].data.at("message").get<std::string>().find("before 5"), std::string::npos);
  // In the summary and its JSON.
  EXPECT_NE(r.stats.describe().find("source warnings 3 (depth_frame_missing 3)"), std::string::npos)
      << r.stats.describe();
  EXPECT_EQ(r.stats.to_json().at("source_warnings"), 3);
  EXPECT_EQ(r.stats.to_json().at("source_warnings_by_kind").at("depth_frame_missing"), 3);
}

TEST(SourceWarnings, ASummaryWithoutFaultsSaysZero) {
  WarningSource src(3, {});
  NullApp app;
  const auto r = run(src, app);
  EXPECT_EQ(r.stats.source_warnings, 0);
  EXPECT_NE(r.stats.describe().find("source warnings 0"), std::string::npos);
  EXPECT_TRUE(r.warnings().empty());
}

TEST(SourceWarnings, RaisedAtTheEndGoOutInALastBlock) {
  WarningSource src(4, {}, /*at_end=*/1);
  NullApp app;  // no finish() events: the warning needs a block of its own
  const auto r = run(src, app);
  ASSERT_EQ(r.frames.size(), 5u);
  const auto& last = r.frames.back();
  EXPECT_EQ(last.frame, -1);
  ASSERT_EQ(last.events.size(), 1u);
  EXPECT_EQ(last.events[0].label, "video_truncated");
  EXPECT_EQ(r.stats.source_warnings_by_kind.at("video_truncated"), 1);
}

TEST(SourceWarnings, TheRateLimitThinsEventsButNotTheCount) {
  WarningSource src(3, {{1, 50}});
  NullApp app;
  PipelineOptions opt;
  opt.warning_limit = {5, 10};
  const auto r = run(src, app, opt);
  EXPECT_EQ(r.stats.source_warnings, 50);
  const auto w = r.warnings();
  ASSERT_EQ(w.size(), 5u + 4u);  // 1-5, then 15, 25, 35, 45
  EXPECT_EQ(w[4].data.at("count"), 5);
  EXPECT_EQ(w[5].data.at("count"), 15);
  EXPECT_EQ(w.back().data.at("count"), 45);
}

TEST(SourceWarnings, ALiveRunThatDropsFramesKeepsTheirWarnings) {
  std::map<int, int> every;
  for (int i = 0; i < 60; ++i) every[i] = 1;
  WarningSource src(60, every, 0, /*live=*/true);
  NullApp app(/*sleep_ms=*/3);  // slower than the source: frames are dropped
  PipelineOptions opt;
  opt.queue_capacity = 1;
  opt.warning_limit = {1000, 1000};
  const auto r = run(src, app, opt);
  EXPECT_GT(r.stats.frames_dropped, 0);
  EXPECT_EQ(r.stats.source_warnings, 60);
  const auto w = r.warnings();
  ASSERT_EQ(w.size(), 60u);  // the dropped frames' warnings ride on later frames
  for (size_t i = 0; i < w.size(); ++i) {
    EXPECT_EQ(w[i].data.at("source_frame"), static_cast<int>(i));
    EXPECT_GE(w[i].frame, w[i].data.at("source_frame").get<int64_t>());  // never before their frame
  }
}

namespace {
/// Waits in read() at frame `wait_at` until interrupted, as a camera reconnecting would.
class WaitingSource : public Source {
 public:
  explicit WaitingSource(int wait_at) : wait_at_(wait_at) {}
  bool read(Frame& f) override {
    if (i_ == wait_at_) {
      waiting = true;
      while (!(interrupted_ && interrupted_())) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      saw_interrupt = true;
      return false;
    }
    f = Frame{};
    f.index = i_++;
    f.color = cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(1));
    return true;
  }
  SourceInfo info() const override { return {"test:waiting", "test", {4, 4}, 30, true, -1, "", {}}; }
  void set_interrupt(std::function<bool()> i) override {
    interrupted_ = std::move(i);
    ++interrupt_calls;
  }
  std::atomic<bool> waiting{false};  ///< read() is waiting to be interrupted
  bool saw_interrupt = false;
  int interrupt_calls = 0;
  std::function<bool()> interrupted_;

 private:
  int wait_at_, i_ = 0;
};
}  // namespace

TEST(SourceWarnings, ACancelledRunInterruptsASourceThatWaits) {
  WaitingSource src(5);
  std::atomic<bool> cancel{false};
  NullApp app;
  app.on_frame = [&](const Frame& f) {
    if (f.index != 2) return;
    while (!src.waiting) std::this_thread::yield();  // cancel once the source waits
    cancel = true;
  };
  PipelineOptions opt;
  opt.cancel = &cancel;
  opt.live_override = 0;
  const auto r = run(src, app, opt);
  EXPECT_TRUE(r.stats.error.empty()) << r.stats.error;
  EXPECT_TRUE(src.saw_interrupt);
  EXPECT_EQ(src.interrupt_calls, 2);  // set for the run, cleared after it
  EXPECT_FALSE(src.interrupted_);      // no dangling predicate into the finished run
}

namespace {
/// Fails at frame 1 once the source is waiting (so the failure finds it there).
class FailingApp : public App {
 public:
  explicit FailingApp(const std::atomic<bool>& waiting) : waiting_(waiting) {}
  void process(const Frame& f, AppOutput&) override {
    if (f.index != 1) return;
    while (!waiting_) std::this_thread::yield();
    throw Error("stage failed on purpose");
  }

 private:
  const std::atomic<bool>& waiting_;
};
}  // namespace

TEST(SourceWarnings, AFailedStageInterruptsASourceThatWaits) {
  WaitingSource src(3);
  FailingApp app(src.waiting);
  PipelineOptions opt;
  opt.live_override = 0;
  const auto r = run(src, app, opt);  // must not wait for ever in the source
  EXPECT_NE(r.stats.error.find("stage failed on purpose"), std::string::npos) << r.stats.error;
  EXPECT_TRUE(src.saw_interrupt);
}
