#pragma once
// Frame-level event sinks. A sink receives the whole frame's events at once (frame index,
// time, events — possibly none), so protocols with per-frame semantics (TUIO's
// alive/set/fseq, the pointer, the glove's "i j angle" blocks) are plain sinks.
// Implementations (stdout, file:PATH, tcp:PORT) live in io/sinks.hpp.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "handsight/core/event.hpp"

namespace handsight {

/// Everything an app reported for one frame. `frame` is -1 for the events an app emits
/// after the last frame (App::finish).
struct FrameEvents {
  int64_t frame = -1;
  double t = 0.0;
  std::vector<Event> events;
};

/// Receives frames' events from the output thread. Threading: one thread at a time.
class EventSink {
 public:
  virtual ~EventSink() = default;
  /// Called once per processed frame, also when it has no events.
  virtual void write(const FrameEvents& f) = 0;
  virtual void flush() {}
  /// Completes the output (file sinks rename their temporary file into place here).
  virtual void close() {}
  /// The run failed: discard incomplete output (file sinks delete their temporary file).
  virtual void abort() { close(); }
  virtual std::string describe() const = 0;
};

/// Forwards every call to another sink: the base of wrappers that add one thing to a sink (a
/// counter, a shared owner) so each names only what it adds. `inner` must outlive it.
class ForwardingSink : public EventSink {
 public:
  explicit ForwardingSink(EventSink& inner) : inner_(inner) {}
  void write(const FrameEvents& f) override { inner_.write(f); }
  void flush() override { inner_.flush(); }
  void close() override { inner_.close(); }
  void abort() override { inner_.abort(); }
  std::string describe() const override { return inner_.describe(); }

 private:
  EventSink& inner_;
};

/// Owns a sink and counts the events written through it into `count` (a run's own tally,
/// against which a file's lines can be checked).
class CountingSink final : public ForwardingSink {
 public:
  CountingSink(std::unique_ptr<EventSink> inner, int64_t& count)
      : ForwardingSink(*inner), inner_(std::move(inner)), count_(count) {}
  void write(const FrameEvents& f) override {
    count_ += static_cast<int64_t>(f.events.size());
    ForwardingSink::write(f);
  }

 private:
  std::unique_ptr<EventSink> inner_;
  int64_t& count_;
};

/// A text wire format an app speaks besides JSON lines (e.g. the glove's "i j angle" blocks):
/// stream sinks (tcp) send its lines after each frame's JSON lines. Threading: the output thread.
class LineProtocol {
 public:
  virtual ~LineProtocol() = default;
  /// Appends the lines for one frame (no trailing newlines) to `lines`.
  virtual void encode(const FrameEvents& f, std::vector<std::string>& lines) = 0;
};

/// Writes every frame to every sink in order.
class SinkSet {
 public:
  void add(std::unique_ptr<EventSink> s) { sinks_.push_back(std::move(s)); }
  void write(const FrameEvents& f);
  void flush();
  void close();
  void abort();
  bool empty() const { return sinks_.empty(); }
  const std::vector<std::unique_ptr<EventSink>>& sinks() const { return sinks_; }

 private:
  std::vector<std::unique_ptr<EventSink>> sinks_;
};

}  // namespace handsight
