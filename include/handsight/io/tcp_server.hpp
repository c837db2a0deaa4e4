#pragma once
// A line-oriented TCP server on 127.0.0.1 (or any address) that many clients can read.
// Every broadcast line goes to every connected client; lines a client sends back are
// handed to `on_line` (the glove's haptic control channel uses this). A slow client
// whose backlog grows past a bound is disconnected rather than stalling the pipeline.
#include <functional>
#include <memory>
#include <string>

namespace handsight {

class TcpServer {
 public:
  using LineHandler = std::function<void(int client_id, const std::string& line)>;
  struct Options {
    std::string bind_address = "127.0.0.1";
    unsigned short port = 0;             ///< 0 = let the OS choose (see port())
    size_t max_backlog_bytes = 4 << 20;  ///< per client
    size_t max_line_bytes = 64 << 10;    ///< longer incoming lines drop the client
  };
  /// Starts listening at once (throws SinkError if the port cannot be bound).
  explicit TcpServer(Options opt, LineHandler on_line = {});
  ~TcpServer();
  TcpServer(const TcpServer&) = delete;
  TcpServer& operator=(const TcpServer&) = delete;

  unsigned short port() const;
  size_t client_count() const;
  /// Queues `line` + '\n' for every client. Thread safe, never blocks on a client.
  void broadcast(const std::string& line);
  /// Sends to one client only (reply on the control channel). Thread safe.
  void send_to(int client_id, const std::string& line);
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace handsight
