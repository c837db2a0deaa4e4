#pragma once
// The studio's HTTP + WebSocket server (Boost.Beast over Asio): static pages from the asset
// folder, one WebSocket endpoint (/ws) for frames, events and commands.
//
// Security, in the order a request meets it:
//  - the listener is 127.0.0.1 unless told otherwise; any other address needs a token, and
//    then every request and upgrade must carry it (`Authorization: Bearer T`, the
//    `X-Handsight-Token` header, `?token=T`, or the cookie the server sets on the first good
//    request, so a page's scripts and its WebSocket carry it too);
//  - the Host header must name this server (no DNS-rebinding page reaches a loopback studio);
//  - header, body and WebSocket message sizes are capped (431 / 413 / close 1009), and reads
//    time out (a slow client cannot hold a connection for ever);
//  - a WebSocket upgrade must come from the studio's own origin (or name none: not a browser);
//  - files only from the asset folder (static_files.hpp).
// A connection's failure ends that connection only: the server keeps serving.
//
// Threading: the server runs its own I/O threads. The handler's calls come from them (one
// connection's calls in order); `broadcast_*` may be called from any thread and never block
// on a client: each connection keeps the latest binary frame only (a slow browser loses
// frames) and a bounded queue of texts (the oldest dropped when full).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

namespace handsight::studio {

struct ServerLimits {
  size_t header_bytes = 16 * 1024;       ///< request line + headers
  size_t body_bytes = 64 * 1024;         ///< request body (the studio takes commands over /ws)
  size_t ws_message_bytes = 256 * 1024;  ///< one WebSocket message from a page
  size_t ws_queued_texts = 512;          ///< texts waiting per connection before the oldest is dropped
  int max_connections = 64;              ///< open connections (HTTP + WebSocket)
  int read_timeout_s = 30;               ///< an HTTP request must arrive within this
};

struct ServerOptions {
  std::string address = "127.0.0.1";
  uint16_t port = 8080;  ///< 0 = any free port (tests); port() tells which
  std::string token;     ///< required on every request when not empty; must be set off loopback
  std::filesystem::path web_root;
  ServerLimits limits;
};

/// One WebSocket client, as the handler sees it. send() may be called from any thread.
class Peer {
 public:
  virtual ~Peer() = default;
  virtual void send_text(std::string text) = 0;
  virtual uint64_t id() const = 0;
};

/// What the server does with WebSocket traffic. Calls come from the I/O threads and must not
/// block for long: hand slow work to a thread of your own and answer through Peer::send_text.
class WebSocketHandler {
 public:
  virtual ~WebSocketHandler() = default;
  virtual void on_open(const std::shared_ptr<Peer>& peer) {}
  /// One text message (any bytes; the handler parses and answers, malformed ones too).
  virtual void on_text(const std::shared_ptr<Peer>& peer, const std::string& text) = 0;
  virtual void on_close(uint64_t peer_id) {}
};

class Server {
 public:
  /// Binds and starts listening; throws InputError for a non-loopback address without a token
  /// or a bad address, Error when the port cannot be bound.
  Server(ServerOptions options, WebSocketHandler& handler, int io_threads = 2);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  uint16_t port() const;
  const ServerOptions& options() const;
  /// To every WebSocket client: a text (JSON) message.
  void broadcast_text(const std::string& text);
  /// To every WebSocket client: a binary message that replaces any not yet sent (frames).
  void broadcast_frame(std::shared_ptr<const std::string> bytes);
  /// WebSocket clients connected now.
  int clients() const;
  /// Stops accepting, closes every connection and joins the I/O threads.
  void stop();

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

/// True for 127.0.0.0/8, ::1 and "localhost".
bool is_loopback_address(const std::string& address);

}  // namespace handsight::studio
