#pragma once
// Event sinks, selected by one string:  stdout | file:PATH | tcp:PORT
// (repeat --events to write several at once).
#include <memory>
#include <string>
#include <vector>

#include "handsight/core/event.hpp"

namespace handsight {

/// Receives events from the output thread. Threading: called from one thread at a time.
class EventSink {
 public:
  virtual ~EventSink() = default;
  virtual void write(const Event& e) = 0;
  /// Raw text line for protocols that are not JSON (e.g. the glove's "i j angle" blocks).
  /// Sinks that only speak JSON ignore it.
  virtual void write_text(const std::string& line) {}
  virtual void flush() {}
  /// Completes the output (file sinks rename their temporary file into place here).
  virtual void close() {}
  /// The run failed: discard incomplete output (file sinks delete their temporary file).
  virtual void abort() { close(); }
  virtual std::string describe() const = 0;
};

/// Throws InputError for a malformed string, SinkError when it cannot be opened.
std::unique_ptr<EventSink> open_sink(const std::string& spec);

/// Writes every event to every sink in order.
class SinkSet {
 public:
  void add(std::unique_ptr<EventSink> s) { sinks_.push_back(std::move(s)); }
  void write(const Event& e);
  void write_text(const std::string& line);
  void flush();
  void close();
  void abort();
  bool empty() const { return sinks_.empty(); }
  const std::vector<std::unique_ptr<EventSink>>& sinks() const { return sinks_; }

 private:
  std::vector<std::unique_ptr<EventSink>> sinks_;
};

}  // namespace handsight
