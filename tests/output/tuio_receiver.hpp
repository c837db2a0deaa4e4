#pragma once
// A TUIO client for the tests: a UDP socket on 127.0.0.1 (an ephemeral port) whose datagrams are
// decoded by liblo's server side (lo_server_dispatch_data on a server bound to a temporary Unix
// socket, so nothing listens beyond loopback). One datagram = one frame's bundle.
#include <lo/lo.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace handsight::testing {

struct TuioSet {
  int32_t session = 0;
  float x = 0, y = 0, vx = 0, vy = 0, accel = 0;
};

/// One decoded /tuio/2Dcur bundle.
struct TuioBundle {
  bool is_bundle = false;          ///< arrived as an OSC bundle (not a bare message)
  std::vector<std::string> order;  ///< the messages' commands in order: source, alive, set..., fseq
  std::vector<std::string> types;  ///< their OSC type tags
  std::string source;
  std::vector<int32_t> alive;
  std::vector<TuioSet> sets;
  int32_t fseq = -1;
  std::vector<std::string> other_paths;  ///< messages to any other OSC path (there must be none)
};

class TuioReceiver {
 public:
  TuioReceiver() {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ok_ = fd_ >= 0 && ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    socklen_t len = sizeof a;
    ok_ = ok_ && ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len) == 0;
    port_ = ntohs(a.sin_port);
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("handsight_tuio_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".sock");
    std::filesystem::remove(path_);
    decoder_ = lo_server_new_with_proto(path_.c_str(), LO_UNIX, nullptr);
    ok_ = ok_ && decoder_;
    if (!decoder_) return;
    lo_server_add_method(decoder_, nullptr, nullptr, &TuioReceiver::on_message, this);
    lo_server_add_bundle_handlers(decoder_, &TuioReceiver::on_bundle_start, &TuioReceiver::on_bundle_end, this);
  }
  ~TuioReceiver() {
    if (decoder_) lo_server_free(decoder_);
    std::error_code ec;
    std::filesystem::remove(path_, ec);
    if (fd_ >= 0) ::close(fd_);
  }
  TuioReceiver(const TuioReceiver&) = delete;
  TuioReceiver& operator=(const TuioReceiver&) = delete;

  bool ok() const { return ok_; }
  unsigned short port() const { return port_; }
  std::string host_port() const { return "127.0.0.1:" + std::to_string(port_); }

  /// The next datagram, decoded; nothing when none arrives within `timeout_ms`.
  std::optional<TuioBundle> next(int timeout_ms = 2000) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return std::nullopt;
    std::vector<char> buf(65536);
    const ssize_t n = ::recv(fd_, buf.data(), buf.size(), 0);
    if (n <= 0) return std::nullopt;
    current_ = TuioBundle{};
    lo_server_dispatch_data(decoder_, buf.data(), static_cast<size_t>(n));
    return current_;
  }

 private:
  static int on_bundle_start(lo_timetag, void* self) {
    static_cast<TuioReceiver*>(self)->current_.is_bundle = true;
    return 0;
  }
  static int on_bundle_end(void*) { return 0; }
  static int on_message(const char* path, const char* types, lo_arg** argv, int argc, lo_message, void* self) {
    TuioBundle& b = static_cast<TuioReceiver*>(self)->current_;
    const std::string t = types ? types : "";
    if (std::string(path) != "/tuio/2Dcur" || argc < 1 || t[0] != 's') {
      b.other_paths.push_back(path);
      return 0;
    }
    const std::string cmd = reinterpret_cast<const char*>(argv[0]);
    b.order.push_back(cmd);
    b.types.push_back(t);
    if (cmd == "source" && t == "ss") b.source = reinterpret_cast<const char*>(argv[1]);
    if (cmd == "alive")
      for (int i = 1; i < argc; ++i)
        if (t[i] == 'i') b.alive.push_back(arg_i(argv[i]));
    if (cmd == "set" && t == "sifffff")
      b.sets.push_back({arg_i(argv[1]), arg_f(argv[2]), arg_f(argv[3]), arg_f(argv[4]), arg_f(argv[5]), arg_f(argv[6])});
    if (cmd == "fseq" && t == "si") b.fseq = arg_i(argv[1]);
    return 0;
  }

  // liblo's arguments sit at 4-byte offsets in the message, but lo_arg (a union with 64-bit
  // members) needs 8-byte alignment: `argv[i]->i` is a misaligned access (UBSan in
  // check-sanitize). The 32-bit values are copied out instead.
  static int32_t arg_i(const lo_arg* a) {
    int32_t v;
    std::memcpy(&v, a, sizeof v);
    return v;
  }
  static float arg_f(const lo_arg* a) {
    float v;
    std::memcpy(&v, a, sizeof v);
    return v;
  }

  int fd_ = -1;
  bool ok_ = false;
  unsigned short port_ = 0;
  std::filesystem::path path_;
  lo_server decoder_ = nullptr;
  TuioBundle current_;
};

}  // namespace handsight::testing
