#pragma once
// Event sinks, selected by one string:  stdout | file:PATH | tcp:PORT
// (repeat --events to write several at once). Each is a frame-level EventSink (core/sink.hpp).
#include <functional>
#include <memory>
#include <string>

#include "handsight/core/control.hpp"
#include "handsight/core/sink.hpp"

namespace handsight {

/// What the runner hands every sink it opens.
struct SinkContext {
  /// Lines clients send back (tcp) go here; each gets its reply on the same connection.
  /// Null = such lines are answered with an error.
  ControlChannel* control = nullptr;
  /// The app's text protocol (AppSpec::line_protocol); stream sinks send its lines after each
  /// frame's JSON lines. Null = JSON only.
  std::function<std::unique_ptr<LineProtocol>()> line_protocol;
};

/// Throws InputError for a malformed string, SinkError when it cannot be opened.
std::unique_ptr<EventSink> open_sink(const std::string& spec, const SinkContext& context = {});

/// A TCP server that takes control-channel commands only (no events): each line a client
/// sends is answered through `control` on the same connection. 127.0.0.1:port.
class ControlServer {
 public:
  ControlServer(unsigned short port, ControlChannel& control);
  ~ControlServer();
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;
  unsigned short port() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace handsight
