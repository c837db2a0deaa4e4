// The studio's HTTP + WebSocket server (see include/handsight/studio/server.hpp).
#include "handsight/studio/server.hpp"

#include <atomic>
#include <deque>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>
#include <utility>  // before Asio: its awaitable.hpp uses std::exchange without including it
#include <vector>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <spdlog/spdlog.h>

#include "handsight/core/error.hpp"
#include "handsight/studio/http_gate.hpp"
#include "handsight/studio/static_files.hpp"

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

namespace handsight::studio {

bool is_loopback_address(const std::string& address) {
  if (address == "localhost") return true;
  boost::system::error_code ec;
  const auto a = asio::ip::make_address(address, ec);
  return !ec && a.is_loopback();
}

namespace {
/// Compares without an early exit, so the time taken says nothing about a guessed token.
bool same_secret(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ (i < b.size() ? b[i] : 0));
  return diff == 0;
}

std::string cookie_value(const std::string& cookies, const std::string& name) {
  std::istringstream in(cookies);
  std::string item;
  while (std::getline(in, item, ';')) {
    const auto b = item.find_first_not_of(' ');
    if (b == std::string::npos) continue;
    item = item.substr(b);
    if (item.rfind(name + "=", 0) == 0) return item.substr(name.size() + 1);
  }
  return "";
}
}  // namespace

HttpVerdict judge_request(const ServerOptions& options, const std::vector<std::string>& allowed_hosts,
                          const http::request<http::string_body>& req) {
  auto refuse = [&](http::status status, std::string why, bool keep_alive) {
    HttpVerdict v;
    v.status = static_cast<int>(status);
    v.why = std::move(why);
    v.keep_alive = keep_alive;
    return v;
  };
  const std::string target(req.target());
  const std::string host(req[http::field::host]);
  const std::string& token = options.token;
  if (!token.empty()) {
    std::string given = query_value(target, "token");
    const std::string auth(req[http::field::authorization]);
    if (given.empty() && auth.rfind("Bearer ", 0) == 0) given = auth.substr(7);
    if (given.empty()) given = std::string(req["X-Handsight-Token"]);
    if (given.empty()) given = cookie_value(std::string(req[http::field::cookie]), kTokenCookie);
    if (!same_secret(given, token))
      return refuse(http::status::unauthorized, "this studio needs its token (?token=T)", req.keep_alive());
  } else {
    // Without a token only loopback listens: a page from elsewhere that re-resolves its
    // name to 127.0.0.1 (DNS rebinding) still sends its own Host, and is refused here.
    bool known = false;
    for (const auto& h : allowed_hosts) known = known || h == host;
    if (!known) return refuse(http::status::forbidden, "unknown Host header", req.keep_alive());
  }
  if (websocket::is_upgrade(req)) {
    if (target.substr(0, target.find('?')) != "/ws")
      return refuse(http::status::not_found, "the WebSocket endpoint is /ws", false);
    const std::string origin(req[http::field::origin]);
    // A browser always names the page's origin: only the studio's own pages may connect
    // (another site open in the same browser must not drive the rig). No Origin: not a browser.
    if (!origin.empty() && origin != "http://" + host)
      return refuse(http::status::forbidden, "WebSocket from another origin", false);
    HttpVerdict v;
    v.action = HttpVerdict::Action::Upgrade;
    return v;
  }
  if (req.method() != http::verb::get && req.method() != http::verb::head)
    return refuse(http::status::method_not_allowed, "only GET and HEAD (commands go over /ws)", req.keep_alive());
  const StaticLookup found = resolve_static(options.web_root, target);
  switch (found.result) {
    case StaticLookup::Result::BadRequest:
      return refuse(http::status::bad_request, found.why, false);
    case StaticLookup::Result::Forbidden:
      return refuse(http::status::forbidden, found.why, false);
    case StaticLookup::Result::NotFound:
      return refuse(http::status::not_found, found.why, req.keep_alive());
    case StaticLookup::Result::Found:
      break;
  }
  HttpVerdict v;
  v.action = HttpVerdict::Action::Serve;
  v.status = 200;
  v.file = found.file;
  v.keep_alive = req.keep_alive();
  v.set_token_cookie = !token.empty();
  return v;
}

HttpVerdict judge_request_bytes(const ServerOptions& options, const std::vector<std::string>& allowed_hosts,
                                std::string_view bytes) {
  http::request_parser<http::string_body> parser;
  parser.header_limit(static_cast<std::uint32_t>(options.limits.header_bytes));
  parser.body_limit(options.limits.body_bytes);
  parser.eager(true);
  beast::error_code ec;
  parser.put(asio::buffer(bytes.data(), bytes.size()), ec);
  if (!ec && !parser.is_done()) parser.put_eof(ec);
  HttpVerdict v;
  if (ec == http::error::header_limit || ec == http::error::buffer_overflow) {
    v.status = 431, v.why = "request headers too large";
  } else if (ec == http::error::body_limit) {
    v.status = 413, v.why = "request body too large";
  } else if (ec || !parser.is_done()) {
    v.status = 400, v.why = "not an HTTP request";
  } else {
    return judge_request(options, allowed_hosts, parser.get());
  }
  return v;
}

class WsSession;

struct Server::Impl {
  ServerOptions options;
  WebSocketHandler& handler;
  std::atomic<int> connections{0};
  std::atomic<uint64_t> next_id{1};
  mutable std::mutex sessions_mutex;
  std::vector<std::weak_ptr<WsSession>> sessions;
  std::vector<std::string> allowed_hosts;  ///< Host header values accepted without a token
  // The io_context last: sessions still queued in it are destroyed with it and touch the
  // members above on the way out.
  asio::io_context ioc;
  tcp::acceptor acceptor{ioc};
  std::vector<std::thread> threads;
  bool stopped = false;

  Impl(ServerOptions o, WebSocketHandler& h) : options(std::move(o)), handler(h) {}
  void accept();
  void add_session(const std::shared_ptr<WsSession>& s);
  template <class F>
  void for_each_session(F f);
};

namespace {
/// Counts a connection for as long as it lives.
class ConnectionSlot {
 public:
  explicit ConnectionSlot(std::atomic<int>& n) : n_(n) { ++n_; }
  ~ConnectionSlot() { --n_; }
  ConnectionSlot(const ConnectionSlot&) = delete;
  ConnectionSlot& operator=(const ConnectionSlot&) = delete;

 private:
  std::atomic<int>& n_;
};
}  // namespace

class WsSession : public Peer, public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket&& socket, Server::Impl& server)
      : server_(server), slot_(server.connections), ws_(std::move(socket)), id_(server.next_id++) {}

  void start(http::request<http::string_body> req) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(server_.options.limits.ws_message_bytes);
    ws_.async_accept(req, beast::bind_front_handler(&WsSession::on_accept, shared_from_this()));
  }
  uint64_t id() const override { return id_; }
  void send_text(std::string text) override {
    asio::post(ws_.get_executor(), [self = shared_from_this(), t = std::move(text)]() mutable {
      if (self->closed_) return;
      if (self->texts_.size() >= self->server_.options.limits.ws_queued_texts) self->texts_.pop_front();
      self->texts_.push_back(std::move(t));
      self->write_next();
    });
  }
  void send_frame(std::shared_ptr<const std::string> bytes) {
    asio::post(ws_.get_executor(), [self = shared_from_this(), b = std::move(bytes)]() mutable {
      if (self->closed_) return;
      self->frame_ = std::move(b);  // an unsent older frame is dropped: the browser is behind
      self->write_next();
    });
  }
  void close() {
    asio::post(ws_.get_executor(), [self = shared_from_this()] {
      if (self->closed_) return;
      self->closed_ = true;
      beast::error_code ec;
      beast::get_lowest_layer(self->ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    });
  }

 private:
  void on_accept(beast::error_code ec) {
    if (ec) return;
    server_.add_session(shared_from_this());
    server_.handler.on_open(shared_from_this());
    read();
  }
  void read() {
    ws_.async_read(in_, beast::bind_front_handler(&WsSession::on_read, shared_from_this()));
  }
  void on_read(beast::error_code ec, size_t) {
    if (ec) {  // closed, timed out, or too big (Beast answers 1009 and closes)
      if (ec == websocket::error::message_too_big) spdlog::warn("studio: a WebSocket message over the limit; closed");
      finish();
      return;
    }
    const bool text = ws_.got_text();
    std::string msg = beast::buffers_to_string(in_.data());
    in_.consume(in_.size());
    if (!text)
      send_text(R"({"ok":false,"error":"binary messages are not commands: send JSON text"})");
    else
      server_.handler.on_text(shared_from_this(), msg);
    read();
  }
  void write_next() {
    if (writing_ || closed_) return;
    if (!texts_.empty()) {
      out_text_ = std::move(texts_.front());
      texts_.pop_front();
      writing_ = true;
      ws_.text(true);
      ws_.async_write(asio::buffer(out_text_), beast::bind_front_handler(&WsSession::on_write, shared_from_this()));
    } else if (frame_) {
      out_frame_ = std::move(frame_);
      writing_ = true;
      ws_.binary(true);
      ws_.async_write(asio::buffer(*out_frame_), beast::bind_front_handler(&WsSession::on_write, shared_from_this()));
    }
  }
  void on_write(beast::error_code ec, size_t) {
    writing_ = false;
    out_frame_.reset();
    if (ec) return finish();
    write_next();
  }
  void finish() {
    if (finished_) return;
    finished_ = true;
    closed_ = true;
    server_.handler.on_close(id_);
  }

  Server::Impl& server_;
  ConnectionSlot slot_;
  websocket::stream<beast::tcp_stream> ws_;
  uint64_t id_;
  beast::flat_buffer in_;
  std::deque<std::string> texts_;
  std::shared_ptr<const std::string> frame_, out_frame_;
  std::string out_text_;
  bool writing_ = false, closed_ = false, finished_ = false;
};

namespace {
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, Server::Impl& server)
      : server_(server),
        slot_(server.connections),
        stream_(std::move(socket)),
        buffer_(server.options.limits.header_bytes + server.options.limits.body_bytes) {}
  void start() { read(); }

 private:
  void read() {
    parser_.emplace();
    parser_->header_limit(static_cast<std::uint32_t>(server_.options.limits.header_bytes));
    parser_->body_limit(server_.options.limits.body_bytes);
    stream_.expires_after(std::chrono::seconds(server_.options.limits.read_timeout_s));
    http::async_read(stream_, buffer_, *parser_, beast::bind_front_handler(&HttpSession::on_read, shared_from_this()));
  }

  void on_read(beast::error_code ec, size_t) {
    if (ec == http::error::end_of_stream) return shut();
    if (ec == http::error::header_limit || ec == http::error::buffer_overflow)
      return refuse(http::status::request_header_fields_too_large, "request headers too large", false);
    if (ec == http::error::body_limit) return refuse(http::status::payload_too_large, "request body too large", false);
    if (ec) return;  // timed out, reset, or not HTTP: drop the connection
    http::request<http::string_body> req = parser_->release();
    const HttpVerdict v = judge_request(server_.options, server_.allowed_hosts, req);
    if (v.action == HttpVerdict::Action::Refuse)
      return refuse(static_cast<http::status>(v.status), v.why, v.keep_alive);
    if (v.action == HttpVerdict::Action::Upgrade) {
      std::make_shared<WsSession>(stream_.release_socket(), server_)->start(std::move(req));
      return;
    }
    std::ifstream in(v.file, std::ios::binary);
    std::ostringstream body;
    body << in.rdbuf();
    auto res = std::make_shared<http::response<http::string_body>>(http::status::ok, req.version());
    res->set(http::field::content_type, mime_type(v.file));
    res->set(http::field::cache_control, "no-cache");
    res->set("X-Content-Type-Options", "nosniff");
    if (v.set_token_cookie)
      res->set(http::field::set_cookie, std::string(kTokenCookie) + "=" + server_.options.token + "; Path=/; HttpOnly; SameSite=Strict");
    if (req.method() == http::verb::get) res->body() = body.str();
    res->content_length(body.str().size());
    res->keep_alive(req.keep_alive());
    send(res);
  }

  void refuse(http::status status, const std::string& why, bool keep_alive) {
    auto res = std::make_shared<http::response<http::string_body>>(status, 11);
    res->set(http::field::content_type, "text/plain; charset=utf-8");
    res->body() = why + "\n";
    res->prepare_payload();
    res->keep_alive(keep_alive);
    send(res);
  }

  void send(const std::shared_ptr<http::response<http::string_body>>& res) {
    stream_.expires_after(std::chrono::seconds(server_.options.limits.read_timeout_s));
    http::async_write(stream_, *res, [self = shared_from_this(), res](beast::error_code ec, size_t) {
      if (ec) return;
      if (!res->keep_alive()) return self->shut();
      self->read();
    });
  }
  void shut() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  }

  Server::Impl& server_;
  ConnectionSlot slot_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};
}  // namespace

void Server::Impl::accept() {
  acceptor.async_accept(asio::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
    if (ec == asio::error::operation_aborted || !acceptor.is_open()) return;
    if (!ec) {
      if (connections.load() >= options.limits.max_connections) {
        beast::error_code ignored;
        socket.close(ignored);  // over the limit: refuse rather than queue
      } else {
        std::make_shared<HttpSession>(std::move(socket), *this)->start();
      }
    }
    accept();
  });
}

void Server::Impl::add_session(const std::shared_ptr<WsSession>& s) {
  std::lock_guard<std::mutex> lock(sessions_mutex);
  std::erase_if(sessions, [](const std::weak_ptr<WsSession>& w) { return w.expired(); });
  sessions.push_back(s);
}

template <class F>
void Server::Impl::for_each_session(F f) {
  std::vector<std::shared_ptr<WsSession>> live;
  {
    std::lock_guard<std::mutex> lock(sessions_mutex);
    for (const auto& w : sessions)
      if (auto s = w.lock()) live.push_back(std::move(s));
  }
  for (const auto& s : live) f(*s);
}

Server::Server(ServerOptions options, WebSocketHandler& handler, int io_threads)
    : impl_(std::make_shared<Impl>(std::move(options), handler)) {
  auto& o = impl_->options;
  if (!is_loopback_address(o.address) && o.token.empty())
    throw InputError("studio: listening on " + o.address + " (not loopback) needs --token T");
  // The token travels in a URL, a header and a cookie: keep to characters none of them escapes.
  for (char ch : o.token)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '-' && ch != '_' && ch != '.' && ch != '~')
      throw InputError("studio: --token may hold only letters, digits and - _ . ~");
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(o.address == "localhost" ? "127.0.0.1" : o.address, ec);
  if (ec) throw InputError("studio: '" + o.address + "' is not an IP address");
  const tcp::endpoint ep(address, o.port);
  impl_->acceptor.open(ep.protocol(), ec);
  if (!ec) impl_->acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) impl_->acceptor.bind(ep, ec);
  if (!ec) impl_->acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) throw Error("studio: cannot listen on " + o.address + ":" + std::to_string(o.port) + ": " + ec.message());
  const std::string p = std::to_string(port());
  for (const std::string h : {"127.0.0.1", "localhost", "[::1]"}) impl_->allowed_hosts.push_back(h + ":" + p);
  impl_->allowed_hosts.push_back((address.is_v6() ? "[" + o.address + "]" : o.address) + ":" + p);
  impl_->accept();
  for (int i = 0; i < std::max(1, io_threads); ++i) impl_->threads.emplace_back([this] { impl_->ioc.run(); });
}

Server::~Server() { stop(); }

uint16_t Server::port() const { return impl_->acceptor.local_endpoint().port(); }
const ServerOptions& Server::options() const { return impl_->options; }

void Server::broadcast_text(const std::string& text) {
  impl_->for_each_session([&](WsSession& s) { s.send_text(text); });
}

void Server::broadcast_frame(std::shared_ptr<const std::string> bytes) {
  impl_->for_each_session([&](WsSession& s) { s.send_frame(bytes); });
}

int Server::clients() const {
  std::lock_guard<std::mutex> lock(impl_->sessions_mutex);
  int n = 0;
  for (const auto& w : impl_->sessions) n += !w.expired();
  return n;
}

void Server::stop() {
  if (impl_->stopped) return;
  impl_->stopped = true;
  asio::post(impl_->ioc, [impl = impl_.get()] {
    beast::error_code ec;
    impl->acceptor.close(ec);
  });
  impl_->for_each_session([](WsSession& s) { s.close(); });
  impl_->ioc.stop();
  for (auto& t : impl_->threads) t.join();
  impl_->threads.clear();
}

}  // namespace handsight::studio
