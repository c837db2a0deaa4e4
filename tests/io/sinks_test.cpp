#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <sys/resource.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <thread>

#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"
#include "handsight/io/sinks.hpp"
#include "handsight/io/tcp_server.hpp"
#include "test_files.hpp"

using namespace handsight;
using namespace handsight::testing;

namespace {
/// A plain blocking TCP client (the way a game or `nc` reads the events).
class Client {
 public:
  explicit Client(unsigned short port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    timeval tv{5, 0};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~Client() { ::close(fd_); }
  bool connected() const { return connected_; }
  void send(const std::string& s) { (void)::write(fd_, s.data(), s.size()); }
  /// Next line without '\n', or "" on timeout / close.
  std::string line() {
    while (true) {
      const auto nl = buf_.find('\n');
      if (nl != std::string::npos) {
        std::string l = buf_.substr(0, nl);
        buf_.erase(0, nl + 1);
        return l;
      }
      char tmp[4096];
      const ssize_t n = ::read(fd_, tmp, sizeof tmp);
      if (n <= 0) return "";
      buf_.append(tmp, static_cast<size_t>(n));
    }
  }

 private:
  int fd_;
  bool connected_ = false;
  std::string buf_;
};

void wait_for_clients(const TcpServer& s, size_t n) {
  for (int i = 0; i < 500 && s.client_count() < n; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(2));
}
}  // namespace

TEST(TcpServer, EveryClientReadsEveryLineInOrder) {
  TcpServer server(TcpServer::Options{});
  ASSERT_GT(server.port(), 0);
  Client a(server.port()), b(server.port());
  ASSERT_TRUE(a.connected());
  ASSERT_TRUE(b.connected());
  wait_for_clients(server, 2);
  ASSERT_EQ(server.client_count(), 2u);
  for (int i = 0; i < 100; ++i) server.broadcast("line " + std::to_string(i));
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(a.line(), "line " + std::to_string(i));
    EXPECT_EQ(b.line(), "line " + std::to_string(i));
  }
}

TEST(TcpServer, LinesFromAClientReachTheHandlerAndCanBeAnswered) {
  std::mutex m;
  std::vector<std::pair<int, std::string>> got;
  TcpServer* self = nullptr;
  TcpServer server(TcpServer::Options{}, [&](int id, const std::string& l) {
    std::lock_guard<std::mutex> lk(m);
    got.emplace_back(id, l);
    self->send_to(id, "ack " + l);
  });
  self = &server;
  Client c(server.port());
  wait_for_clients(server, 1);
  c.send("{\"haptic\":\"heartbeat\"}\r\nsecond\n");
  EXPECT_EQ(c.line(), "ack {\"haptic\":\"heartbeat\"}");
  EXPECT_EQ(c.line(), "ack second");
  std::lock_guard<std::mutex> lk(m);
  ASSERT_EQ(got.size(), 2u);
}

TEST(TcpServer, AHostileOverlongLineDropsOnlyThatClient) {
  TcpServer::Options o;
  o.max_line_bytes = 1024;
  TcpServer server(o);
  Client bad(server.port()), good(server.port());
  wait_for_clients(server, 2);
  bad.send(std::string(5000, 'x'));  // no newline, over the bound
  for (int i = 0; i < 500 && server.client_count() > 1; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  EXPECT_EQ(server.client_count(), 1u);
  server.broadcast("still here");
  EXPECT_EQ(good.line(), "still here");
}

TEST(TcpServer, APortInUseIsAClearError) {
  TcpServer first(TcpServer::Options{});
  TcpServer::Options o;
  o.port = first.port();
  try {
    TcpServer second(o);
    FAIL() << "bound the same port twice";
  } catch (const SinkError& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(first.port())), std::string::npos);
  }
}

namespace {
unsigned short free_port() {
  TcpServer probe(TcpServer::Options{});
  return probe.port();
}
/// A protocol that sends "frame N: K events" after each frame's JSON lines.
class CountingProtocol final : public LineProtocol {
 public:
  void encode(const FrameEvents& f, std::vector<std::string>& lines) override {
    lines.push_back("frame " + std::to_string(f.frame) + ": " + std::to_string(f.events.size()) + " events");
  }
};
}  // namespace

TEST(Sinks, TcpSinkSendsJsonLinesThenTheAppsProtocolLines) {
  const unsigned short port = free_port();
  SinkContext ctx;
  ctx.line_protocol = [] { return std::make_unique<CountingProtocol>(); };
  auto sink = open_sink("tcp:" + std::to_string(port), ctx);
  Client c(port);
  ASSERT_TRUE(c.connected());
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  FrameEvents f{3, 0.1, {Event::make(EventType::Pose, "glove", 3, 0.1)}};
  f.events[0].label = "fist";
  sink->write(f);
  sink->write(FrameEvents{4, 0.13, {}});  // a frame without events still gets its protocol line
  sink->close();                          // drains what was queued before closing
  const auto j = nlohmann::json::parse(c.line());
  EXPECT_EQ(j["label"], "fist");
  EXPECT_EQ(c.line(), "frame 3: 1 events");
  EXPECT_EQ(c.line(), "frame 4: 0 events");
}

TEST(Sinks, TcpSinkAnswersEveryClientLineThroughTheControlChannel) {
  const unsigned short port = free_port();
  ControlChannel control;
  control.add_handler("ping", [](const nlohmann::json& cmd, const std::string&) {
    return nlohmann::json{{"ack", "ping"}, {"ok", true}, {"n", cmd["ping"]}};
  });
  SinkContext ctx;
  ctx.control = &control;
  auto sink = open_sink("tcp:" + std::to_string(port), ctx);
  Client c(port);
  ASSERT_TRUE(c.connected());
  c.send("{\"ping\": 7}\n");
  auto reply = nlohmann::json::parse(c.line());
  EXPECT_EQ(reply["ack"], "ping");
  EXPECT_EQ(reply["n"], 7);
  c.send("not json\n");  // a hostile line gets an error reply, the connection stays
  reply = nlohmann::json::parse(c.line());
  EXPECT_EQ(reply["ok"], false);
  c.send("{\"reboot\": 1}\n");
  reply = nlohmann::json::parse(c.line());
  EXPECT_EQ(reply["ok"], false);
  EXPECT_NE(reply["error"].get<std::string>().find("ping"), std::string::npos);  // names what it handles
  sink->close();
}

TEST(Sinks, ControlServerTakesCommandsOnItsOwnPort) {
  ControlChannel control;
  control.add_handler("ping", [](const nlohmann::json&, const std::string&) { return nlohmann::json{{"ok", true}}; });
  const unsigned short port = free_port();
  ControlServer server(port, control);
  EXPECT_EQ(server.port(), port);
  Client c(port);
  ASSERT_TRUE(c.connected());
  c.send("{\"ping\": 1}\n");
  EXPECT_EQ(nlohmann::json::parse(c.line())["ok"], true);
}

TEST(Sinks, FileSinkAppearsOnlyWhenClosed) {
  const auto d = fresh_dir("filesink");
  const auto path = d / "sub" / "events.jsonl";
  auto sink = open_sink("file:" + path.string());
  for (int i = 0; i < 3; ++i)
    sink->write(FrameEvents{i, i / 30.0, {Event::make(EventType::Frame, "view", i, i / 30.0)}});
  EXPECT_FALSE(std::filesystem::exists(path));
  sink->close();
  std::ifstream in(path);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    EXPECT_EQ(event_from_json(nlohmann::json::parse(line)).frame, n);
    ++n;
  }
  EXPECT_EQ(n, 3);
}

namespace {
/// In a child process (gtest's death-test fork), files may grow to `limit` bytes: writing past
/// it fails with EFBIG, as a full disk fails with ENOSPC (SIGXFSZ ignored, so the write
/// returns the error instead of killing the process).
void limit_file_size(rlim_t limit) {
  std::signal(SIGXFSZ, SIG_IGN);
  const rlimit r{limit, limit};
  setrlimit(RLIMIT_FSIZE, &r);
}
/// Exits 0 when `what` says the write failed and why, and neither the file nor its temporary
/// sibling is left; else prints the reason and exits 1.
[[noreturn]] void expect_clean_failure(const std::string& what, const std::filesystem::path& path) {
  const bool named = what.find(path.string()) != std::string::npos;
  const bool why = what.find("failed") != std::string::npos && what.find("file size limit") != std::string::npos;
  const bool gone = !std::filesystem::exists(path) && !std::filesystem::exists(temp_sibling(path));
  if (named && why && gone) std::_Exit(0);
  std::fprintf(stderr, "message '%s', named %d, reason %d, nothing left %d\n", what.c_str(), named, why, gone);
  std::_Exit(1);
}
}  // namespace

TEST(Sinks, AFullDiskIsAClearSinkErrorAndLeavesNoFileLookingComplete) {
  // The disk fills while the run writes (the limit hit by a write of the buffered lines), and
  // at the end (the last buffered lines only reach the file when it is closed: an unchecked
  // close once renamed a truncated file into place).
  const auto d = fresh_dir("filesink_full");
  for (const int frames : {2000, 3}) {
    const auto path = d / ("events_" + std::to_string(frames) + ".jsonl");
    EXPECT_EXIT(
        {
          limit_file_size(100);  // under 3 lines: the buffered lines fail only when flushed
          try {
            auto sink = open_sink("file:" + path.string());
            for (int i = 0; i < frames; ++i)
              sink->write(FrameEvents{i, i / 30.0, {Event::make(EventType::Frame, "view", i, i / 30.0)}});
            sink->close();
            std::fprintf(stderr, "no error\n");
            std::_Exit(1);
          } catch (const SinkError& e) {
            expect_clean_failure(e.what(), path);
          }
        },
        ::testing::ExitedWithCode(0), "")
        << frames << " frames";
  }
}

TEST(Sinks, AnAtomicOutputOnAFullDiskIsAClearErrorAndKeepsTheOldFile) {
  const auto d = fresh_dir("atomic_full");
  const auto path = d / "calibration.yml";
  write_file_atomic(path, "old: 1\n");
  EXPECT_EXIT(
      {
        limit_file_size(100);
        try {
          write_file_atomic(path, std::string(1000, 'x'));
          std::_Exit(1);
        } catch (const Error& e) {
          // The old file stays whole: only the temporary one is gone.
          const std::string what = e.what();
          const bool ok = what.find(path.string()) != std::string::npos &&
                          what.find("file size limit") != std::string::npos && read_file(path) == "old: 1\n" &&
                          !std::filesystem::exists(temp_sibling(path));
          std::_Exit(ok ? 0 : 1);
        }
      },
      ::testing::ExitedWithCode(0), "");
  EXPECT_EQ(read_file(path), "old: 1\n");
}

TEST(Sinks, BadSinkStringsAreClearErrors) {
  EXPECT_THROW(open_sink("udp:9000"), InputError);
  EXPECT_THROW(open_sink("tcp:port"), InputError);
  EXPECT_THROW(open_sink("tcp:70000"), InputError);
  EXPECT_THROW(open_sink("file:"), InputError);
  EXPECT_THROW(open_sink("file:/proc/nonexistent/dir/x.jsonl"), SinkError);
}
