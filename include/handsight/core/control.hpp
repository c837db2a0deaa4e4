#pragma once
// The control channel: commands in, replies out. Owned by the runner and shared by every sink
// that can talk back (a tcp:PORT client today, the studio's WebSocket later). An app adds a
// handler for the commands it understands when it is created (AppContext::control); nothing
// is global, so two runs in one process never see each other's handlers.
//
// A command is one JSON object per line; it is routed by the first top-level key that names a
// handler ({"haptic":"heartbeat",...} goes to the "haptic" handler). Every line gets exactly
// one reply line: the handler's, or {"ok":false,"error":...} for malformed JSON, a non-object
// or a command nobody handles.
//
// Threading: handle() may be called from any thread (each sink's server thread); it
// serialises calls into the handlers, so a handler needs no lock of its own.
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace handsight {

class ControlChannel {
 public:
  /// Gets the parsed command (the whole object) and the raw line; returns the reply object.
  /// A handler may throw Error: the reply is then {"ack":NAME,"ok":false,"error":what()}.
  using Handler = std::function<nlohmann::json(const nlohmann::json& command, const std::string& line)>;

  /// Routes commands that have key `name` to `handler` (replacing an earlier one).
  void add_handler(const std::string& name, Handler handler);
  /// Names of the commands handled, sorted.
  std::vector<std::string> commands() const;
  /// One command line -> its reply line (no trailing newline). Never throws.
  std::string handle(const std::string& line);

 private:
  mutable std::mutex mutex_;
  std::map<std::string, Handler> handlers_;
};

}  // namespace handsight
