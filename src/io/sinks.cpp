// Event sinks: stdout, file:PATH (atomic), tcp:PORT (many readers, commands back), and the
// command-only control server.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <type_traits>

#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"
#include "handsight/io/sinks.hpp"
#include "handsight/io/tcp_server.hpp"

namespace fs = std::filesystem;

namespace handsight {
namespace {

class StdoutSink final : public EventSink {
 public:
  void write(const FrameEvents& f) override {
    for (const auto& e : f.events) std::fputs((to_json_line(e) + "\n").c_str(), stdout);
  }
  void flush() override { std::fflush(stdout); }
  void close() override { std::fflush(stdout); }
  std::string describe() const override { return "stdout"; }
};

/// JSON lines into a temporary sibling, on the disk and renamed onto PATH by close() (an
/// AtomicFile); abort() deletes it. A full disk is a SinkError naming the file, the run fails
/// and no file with the final name is left looking complete.
class FileSink final : public EventSink {
 public:
  explicit FileSink(const fs::path& path)
      : file_(guard([&] { return std::make_unique<AtomicFile>(path, "file:"); })) {}
  void write(const FrameEvents& f) override {
    guard([&] {
      for (const auto& e : f.events) {
        file_->append(to_json_line(e));
        file_->append("\n", 1);
      }
    });
  }
  void flush() override {
    guard([&] { file_->flush(); });
  }
  void close() override {
    guard([&] { file_->commit(); });
  }
  void abort() override { file_->discard(); }
  std::string describe() const override { return "file:" + file_->path().string(); }

 private:
  /// Runs `f`; the file's errors (a full disk, a folder not writable) become SinkErrors, which
  /// stop the run.
  template <class F>
  static std::invoke_result_t<F> guard(F&& f) {
    try {
      return f();
    } catch (const SinkError&) {
      throw;
    } catch (const Error& e) {
      throw SinkError(e.what());
    }
  }
  std::unique_ptr<AtomicFile> file_;
};

/// Lines from a client -> the control channel -> the reply to that client only.
TcpServer::LineHandler control_replies(ControlChannel* control, TcpServer*& server) {
  return [control, &server](int client, const std::string& line) {
    const std::string reply = control ? control->handle(line) : R"({"ok":false,"error":"this run takes no commands"})";
    if (server) server->send_to(client, reply);
  };
}

class TcpSink final : public EventSink {
 public:
  TcpSink(unsigned short port, const SinkContext& ctx)
      : protocol_(ctx.line_protocol ? ctx.line_protocol() : nullptr),
        server_(TcpServer::Options{"127.0.0.1", port}, control_replies(ctx.control, self_)) {
    self_ = &server_;
  }
  ~TcpSink() override { self_ = nullptr; }
  void write(const FrameEvents& f) override {
    for (const auto& e : f.events) server_.broadcast(to_json_line(e));
    if (!protocol_) return;
    lines_.clear();
    protocol_->encode(f, lines_);
    for (const auto& line : lines_) server_.broadcast(line);
  }
  void close() override { server_.stop(); }
  std::string describe() const override { return "tcp:" + std::to_string(server_.port()); }

 private:
  std::unique_ptr<LineProtocol> protocol_;
  std::vector<std::string> lines_;
  TcpServer* self_ = nullptr;  // set once server_ exists; the handler reads it on the server's thread
  TcpServer server_;
};

}  // namespace

struct ControlServer::Impl {
  TcpServer* self = nullptr;
  TcpServer server;
  Impl(unsigned short port, ControlChannel& control)
      : server(TcpServer::Options{"127.0.0.1", port}, control_replies(&control, self)) {
    self = &server;
  }
};

ControlServer::ControlServer(unsigned short port, ControlChannel& control)
    : impl_(std::make_unique<Impl>(port, control)) {}
ControlServer::~ControlServer() {
  impl_->self = nullptr;
  impl_->server.stop();
}
unsigned short ControlServer::port() const { return impl_->server.port(); }

std::unique_ptr<EventSink> open_sink(const std::string& spec, const SinkContext& context) {
  if (spec == "stdout" || spec == "-") return std::make_unique<StdoutSink>();
  const auto colon = spec.find(':');
  const std::string scheme = spec.substr(0, colon);
  const std::string arg = colon == std::string::npos ? "" : spec.substr(colon + 1);
  if (scheme == "file") {
    if (arg.empty()) throw InputError("events 'file:': needs a path, e.g. file:out/events.jsonl");
    return std::make_unique<FileSink>(arg);
  }
  if (scheme == "tcp") {
    char* end = nullptr;
    const long port = std::strtol(arg.c_str(), &end, 10);
    if (arg.empty() || *end != '\0' || port < 0 || port > 65535)
      throw InputError("events '" + spec + "': expected tcp:PORT with PORT in 0-65535");
    return std::make_unique<TcpSink>(static_cast<unsigned short>(port), context);
  }
  throw InputError("events '" + spec + "': unknown sink (use stdout, file:PATH or tcp:PORT)");
}

}  // namespace handsight
