// Event sinks: stdout, file:PATH (atomic), tcp:PORT (many readers).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>

#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"
#include "handsight/io/sink.hpp"
#include "handsight/io/tcp_control.hpp"
#include "handsight/io/tcp_server.hpp"

namespace fs = std::filesystem;

namespace handsight {
namespace {

class StdoutSink final : public EventSink {
 public:
  void write(const Event& e) override { std::fputs((to_json_line(e) + "\n").c_str(), stdout); }
  void flush() override { std::fflush(stdout); }
  void close() override { std::fflush(stdout); }
  std::string describe() const override { return "stdout"; }
};

/// JSON lines into a temporary sibling, renamed onto PATH by close(); abort() deletes it.
class FileSink final : public EventSink {
 public:
  explicit FileSink(fs::path path) : path_(std::move(path)), tmp_(temp_sibling(path_)) {
    std::error_code ec;
    if (path_.has_parent_path()) fs::create_directories(path_.parent_path(), ec);
    out_.open(tmp_, std::ios::trunc);
    if (!out_) throw SinkError("file:" + path_.string() + ": cannot be written");
  }
  ~FileSink() override { abort(); }
  void write(const Event& e) override {
    out_ << to_json_line(e) << '\n';
    if (!out_) throw SinkError("file:" + path_.string() + ": write failed (disk full?)");
  }
  void flush() override { out_.flush(); }
  void close() override {
    if (!out_.is_open()) return;
    out_.close();
    std::error_code ec;
    fs::rename(tmp_, path_, ec);
    if (ec) throw SinkError("file:" + path_.string() + ": " + ec.message());
  }
  void abort() override {
    if (!out_.is_open()) return;
    out_.close();
    std::error_code ec;
    fs::remove(tmp_, ec);
  }
  std::string describe() const override { return "file:" + path_.string(); }

 private:
  fs::path path_, tmp_;
  std::ofstream out_;
};

class TcpSink final : public EventSink {
 public:
  // Lines clients send back go to the installed control handler (tcp_control.hpp); its
  // reply goes to that client only.
  explicit TcpSink(unsigned short port)
      : control_(tcp_control_handler()),
        server_(TcpServer::Options{"127.0.0.1", port}, [this](int client, const std::string& line) {
          if (!control_) return;
          const std::string reply = control_(line);
          if (!reply.empty()) server_.send_to(client, reply);
        }) {}
  void write(const Event& e) override { server_.broadcast(to_json_line(e)); }
  void write_text(const std::string& line) override { server_.broadcast(line); }
  void close() override { server_.stop(); }
  std::string describe() const override { return "tcp:" + std::to_string(server_.port()); }

 private:
  TcpControlHandler control_;
  TcpServer server_;
};

std::mutex& control_mutex() {
  static std::mutex m;
  return m;
}
TcpControlHandler& control_slot() {
  static TcpControlHandler h;
  return h;
}

}  // namespace

void set_tcp_control_handler(TcpControlHandler handler) {
  std::lock_guard<std::mutex> lock(control_mutex());
  control_slot() = std::move(handler);
}

TcpControlHandler tcp_control_handler() {
  std::lock_guard<std::mutex> lock(control_mutex());
  return control_slot();
}

std::unique_ptr<EventSink> open_sink(const std::string& spec) {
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
    return std::make_unique<TcpSink>(static_cast<unsigned short>(port));
  }
  throw InputError("events '" + spec + "': unknown sink (use stdout, file:PATH or tcp:PORT)");
}

void SinkSet::write(const Event& e) {
  for (auto& s : sinks_) s->write(e);
}
void SinkSet::write_text(const std::string& line) {
  for (auto& s : sinks_) s->write_text(line);
}
void SinkSet::flush() {
  for (auto& s : sinks_) s->flush();
}
void SinkSet::close() {
  for (auto& s : sinks_) s->close();
}
void SinkSet::abort() {
  for (auto& s : sinks_) s->abort();
}

}  // namespace handsight
