#include "handsight/io/tcp_server.hpp"

#include <atomic>
#include <chrono>
#include <deque>
#include <map>
#include <mutex>
#include <thread>
#include <utility>

#include <boost/asio.hpp>

#include "handsight/core/error.hpp"
#include "handsight/core/log.hpp"

namespace asio = boost::asio;
using asio::ip::tcp;

namespace handsight {

namespace {
class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket s, int id, const TcpServer::Options& opt, TcpServer::LineHandler* on_line,
          std::function<void(int)> on_close, std::atomic<int64_t>& pending)
      : socket_(std::move(s)),
        id_(id),
        opt_(opt),
        on_line_(on_line),
        on_close_(std::move(on_close)),
        pending_(pending) {}

  void start() { read_more(); }

  /// Called on the io thread.
  void enqueue(std::shared_ptr<const std::string> msg) {
    if (closed_) return;
    backlog_ += msg->size();
    if (backlog_ > opt_.max_backlog_bytes) {
      spdlog::warn("tcp client {} too slow ({} bytes queued): disconnected", id_, backlog_);
      close();
      return;
    }
    const bool idle = out_.empty();
    pending_ += static_cast<int64_t>(msg->size());
    out_.push_back(std::move(msg));
    if (idle) write_next();
  }

  void close() {
    if (closed_) return;
    closed_ = true;
    for (const auto& m : out_) pending_ -= static_cast<int64_t>(m->size());
    out_.clear();
    boost::system::error_code ec;
    socket_.shutdown(tcp::socket::shutdown_both, ec);
    socket_.close(ec);
    on_close_(id_);
  }

 private:
  void read_more() {
    auto self = shared_from_this();
    asio::async_read_until(socket_, asio::dynamic_buffer(in_, opt_.max_line_bytes), '\n',
                           [this, self](boost::system::error_code ec, size_t n) {
                             if (ec) {
                               if (ec == asio::error::not_found)
                                 spdlog::warn("tcp client {} sent a line over {} bytes: disconnected", id_,
                                              opt_.max_line_bytes);
                               close();
                               return;
                             }
                             std::string line = in_.substr(0, n - 1);
                             in_.erase(0, n);
                             if (!line.empty() && line.back() == '\r') line.pop_back();
                             if (on_line_ && *on_line_) {
                               try {
                                 (*on_line_)(id_, line);
                               } catch (const std::exception& e) {
                                 spdlog::warn("tcp client {}: {}", id_, e.what());
                               }
                             }
                             read_more();
                           });
  }
  void write_next() {
    auto self = shared_from_this();
    asio::async_write(socket_, asio::buffer(*out_.front()), [this, self](boost::system::error_code ec, size_t n) {
      if (ec) {
        close();
        return;
      }
      if (out_.empty()) return;  // closed meanwhile
      backlog_ -= out_.front()->size();
      pending_ -= static_cast<int64_t>(out_.front()->size());
      out_.pop_front();
      if (!out_.empty()) write_next();
    });
  }

  tcp::socket socket_;
  int id_;
  const TcpServer::Options& opt_;
  TcpServer::LineHandler* on_line_;
  std::function<void(int)> on_close_;
  std::string in_;
  std::deque<std::shared_ptr<const std::string>> out_;
  size_t backlog_ = 0;
  bool closed_ = false;
  std::atomic<int64_t>& pending_;  // bytes queued over all sessions (for a draining stop)
};
}  // namespace

struct TcpServer::Impl {
  Options opt;
  LineHandler on_line;
  asio::io_context io;
  tcp::acceptor acceptor{io};
  std::map<int, std::shared_ptr<Session>> sessions;  // io thread only
  std::atomic<size_t> count{0};
  std::atomic<int64_t> pending{0};
  std::atomic<int64_t> posted{0};  // broadcasts posted but not yet queued to sessions
  int next_id = 1;
  std::thread thread;
  std::atomic<bool> stopped{false};
  unsigned short port = 0;

  void accept() {
    acceptor.async_accept([this](boost::system::error_code ec, tcp::socket s) {
      if (ec) {
        if (ec != asio::error::operation_aborted) spdlog::warn("tcp accept: {}", ec.message());
        if (!acceptor.is_open()) return;
      } else {
        const int id = next_id++;
        boost::system::error_code nd;
        s.set_option(tcp::no_delay(true), nd);
        auto sess = std::make_shared<Session>(
            std::move(s), id, opt, &on_line,
            [this](int cid) {
              sessions.erase(cid);
              count = sessions.size();
            },
            pending);
        sessions[id] = sess;
        count = sessions.size();
        sess->start();
      }
      accept();
    });
  }
};

TcpServer::TcpServer(Options opt, LineHandler on_line) : impl_(std::make_unique<Impl>()) {
  impl_->opt = std::move(opt);
  impl_->on_line = std::move(on_line);
  try {
    const auto addr = asio::ip::make_address(impl_->opt.bind_address);
    tcp::endpoint ep(addr, impl_->opt.port);
    impl_->acceptor.open(ep.protocol());
    impl_->acceptor.set_option(tcp::acceptor::reuse_address(true));
    impl_->acceptor.bind(ep);
    impl_->acceptor.listen();
    impl_->port = impl_->acceptor.local_endpoint().port();
  } catch (const boost::system::system_error& e) {
    throw SinkError("tcp:" + std::to_string(impl_->opt.port) + ": cannot listen on " + impl_->opt.bind_address + " (" +
                    e.code().message() + ")");
  }
  impl_->accept();
  impl_->thread = std::thread([this] { impl_->io.run(); });
}

TcpServer::~TcpServer() { stop(); }

void TcpServer::stop() {
  if (impl_->stopped.exchange(true)) return;
  // Let what was already broadcast reach the clients (bounded: a stuck client cannot hold us).
  for (int i = 0; i < 200 && (impl_->posted > 0 || impl_->pending > 0); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  asio::post(impl_->io, [this] {
    boost::system::error_code ec;
    impl_->acceptor.close(ec);
    auto sessions = impl_->sessions;
    for (auto& [id, s] : sessions) s->close();
  });
  // Let queued writes go out, then stop.
  asio::post(impl_->io, [this] { impl_->io.stop(); });
  if (impl_->thread.joinable()) impl_->thread.join();
}

unsigned short TcpServer::port() const { return impl_->port; }
size_t TcpServer::client_count() const { return impl_->count; }

void TcpServer::broadcast(const std::string& line) {
  if (impl_->stopped) return;
  auto msg = std::make_shared<const std::string>(line + "\n");
  ++impl_->posted;
  asio::post(impl_->io, [this, msg] {
    auto sessions = impl_->sessions;
    for (auto& [id, s] : sessions) s->enqueue(msg);
    --impl_->posted;
  });
}

void TcpServer::send_to(int client_id, const std::string& line) {
  if (impl_->stopped) return;
  auto msg = std::make_shared<const std::string>(line + "\n");
  asio::post(impl_->io, [this, msg, client_id] {
    auto it = impl_->sessions.find(client_id);
    if (it != impl_->sessions.end()) it->second->enqueue(msg);
  });
}

}  // namespace handsight
