// TUIO 1.1 /tuio/2Dcur over OSC/UDP through liblo: session bookkeeping per touch id, one bundle
// per frame (see tuio.hpp for what is sent and when).
#include "handsight/output/tuio.hpp"

#include <arpa/inet.h>
#include <lo/lo.h>
#include <netdb.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <map>

#include "handsight/core/error.hpp"
#include "handsight/core/log.hpp"
#include "screen_point.hpp"

namespace handsight {
namespace {

constexpr const char* kPath = "/tuio/2Dcur";

/// One TUIO cursor: a touch between its touch_down and touch_up.
struct Cursor {
  int32_t session = 0;
  cv::Point2d pos;    ///< normalised screen position
  cv::Point2d vel;    ///< normalised units per second
  double accel = 0;   ///< change of speed per second
  double t = 0;       ///< frame time of `pos`
  bool sent = false;  ///< has been in a bundle
  bool up = false;    ///< touch_up came before it was ever sent: drop after this frame's bundle
};

/// Moves `c` to `pos` seen at time `t`; velocity and acceleration need a later frame time.
void update(Cursor& c, cv::Point2d pos, double t) {
  const double dt = t - c.t;
  if (dt > 0) {
    const cv::Point2d v = (pos - c.pos) / dt;
    c.accel = (std::hypot(v.x, v.y) - std::hypot(c.vel.x, c.vel.y)) / dt;
    c.vel = v;
    c.t = t;
  }
  c.pos = pos;
}

std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0 || !buf[0]) return "localhost";
  return buf;
}

/// The IPv4 address of `host` as text; throws SinkError naming `spec` and the host.
std::string resolve_ipv4(const std::string& host, const std::string& spec) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* res = nullptr;
  const int rc = ::getaddrinfo(host.c_str(), nullptr, &hints, &res);
  if (rc != 0 || !res)
    throw SinkError("tuio '" + spec + "': cannot resolve host '" + host + "' (" + ::gai_strerror(rc) + ")");
  char text[INET_ADDRSTRLEN] = {};
  ::inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(res->ai_addr)->sin_addr, text, sizeof text);
  ::freeaddrinfo(res);
  return text;
}

}  // namespace

TuioTarget parse_tuio_target(const std::string& host_port) {
  TuioTarget t;
  const auto colon = host_port.rfind(':');
  const std::string host = host_port.substr(0, colon);
  if (!host.empty()) t.host = host;
  if (colon == std::string::npos) return t;
  const std::string port = host_port.substr(colon + 1);
  char* end = nullptr;
  const long p = std::strtol(port.c_str(), &end, 10);
  if (port.empty() || *end != '\0' || p < 1 || p > 65535)
    throw InputError("tuio '" + host_port + "': expected HOST:PORT with PORT in 1-65535 (default 127.0.0.1:3333)");
  t.port = static_cast<unsigned short>(p);
  return t;
}

struct TuioSink::Impl {
  TuioTarget target;
  std::string spec;
  lo_address address = nullptr;
  std::string source = "handsight@" + host_name();
  std::map<int, Cursor> cursors;  ///< by touch id
  int32_t next_session = 1;
  int64_t last_fseq = 0;
  bool quiet = false;  ///< an empty bundle went out and nothing has happened since
  int64_t sent = 0;
  bool send_failed = false;
  output_detail::SkipReport skips{"tuio"};

  /// Sends one bundle: source, alive, a set per cursor, fseq.
  void send(int64_t frame) {
    const int64_t fseq = std::min<int64_t>(std::max(last_fseq + 1, frame + 1), INT32_MAX);
    last_fseq = fseq;
    std::vector<const Cursor*> alive;
    for (const auto& [id, c] : cursors) alive.push_back(&c);
    std::sort(alive.begin(), alive.end(), [](const Cursor* a, const Cursor* b) { return a->session < b->session; });

    lo_bundle b = lo_bundle_new(LO_TT_IMMEDIATE);
    lo_message m = lo_message_new();
    lo_message_add_string(m, "source");
    lo_message_add_string(m, source.c_str());
    lo_bundle_add_message(b, kPath, m);
    m = lo_message_new();
    lo_message_add_string(m, "alive");
    for (const Cursor* c : alive) lo_message_add_int32(m, c->session);
    lo_bundle_add_message(b, kPath, m);
    for (const Cursor* c : alive) {
      m = lo_message_new();
      lo_message_add_string(m, "set");
      lo_message_add_int32(m, c->session);
      for (double v : {c->pos.x, c->pos.y, c->vel.x, c->vel.y, c->accel})
        lo_message_add_float(m, static_cast<float>(v));
      lo_bundle_add_message(b, kPath, m);
    }
    m = lo_message_new();
    lo_message_add_string(m, "fseq");
    lo_message_add_int32(m, static_cast<int32_t>(fseq));
    lo_bundle_add_message(b, kPath, m);
    if (lo_send_bundle(address, b) < 0 && !send_failed) {
      send_failed = true;
      const char* why = lo_address_errstr(address);
      spdlog::warn("tuio -> {}: send failed ({}); the run goes on, later failures are not reported", spec,
                   why ? why : "unknown reason");
    }
    lo_bundle_free_recursive(b);
    ++sent;
    for (auto& [id, c] : cursors) c.sent = true;
    // A tap that came and went within this frame leaves `alive` in the next bundle, which must go out.
    const bool dropped = std::erase_if(cursors, [](const auto& kv) { return kv.second.up; }) > 0;
    quiet = cursors.empty() && !dropped;
  }
};

TuioSink::TuioSink(const TuioTarget& target) : impl_(std::make_unique<Impl>()) {
  impl_->target = target;
  impl_->spec = target.host + ":" + std::to_string(target.port);
  const std::string ip = resolve_ipv4(target.host, impl_->spec);
  impl_->address = lo_address_new(ip.c_str(), std::to_string(target.port).c_str());
  if (!impl_->address) throw SinkError("tuio '" + impl_->spec + "': cannot make an OSC address");
}

TuioSink::~TuioSink() {
  try {
    close();
  } catch (...) {
  }
}

void TuioSink::write(const FrameEvents& f) {
  Impl& s = *impl_;
  if (!s.address) return;
  bool changed = false;
  for (const Event& e : f.events) {
    if (e.type != EventType::TouchDown && e.type != EventType::TouchMove && e.type != EventType::TouchUp) continue;
    if (e.type == EventType::TouchUp) {
      const auto it = s.cursors.find(e.id);
      if (it == s.cursors.end()) continue;
      if (it->second.sent)
        s.cursors.erase(it);
      else
        it->second.up = true;
      changed = true;
      continue;
    }
    const auto pos = output_detail::normalised_screen(e);
    if (!pos) {
      s.skips.skipped(e, "no screen position or data.screen_size [W, H]");
      continue;
    }
    auto it = s.cursors.find(e.id);
    if (e.type == EventType::TouchDown || it == s.cursors.end() || it->second.up) {
      Cursor c;
      c.session = s.next_session++;
      c.pos = *pos;
      c.t = f.t;
      s.cursors[e.id] = c;  // a repeated touch_down is a new contact: a new session
    } else {
      update(it->second, *pos, f.t);
    }
    changed = true;
  }
  if (s.cursors.empty() && !changed && s.quiet) return;
  s.send(f.frame);
}

void TuioSink::close() {
  Impl& s = *impl_;
  if (!s.address) return;
  if (!s.cursors.empty()) {
    s.cursors.clear();
    s.send(-1);
  }
  lo_address_free(s.address);
  s.address = nullptr;
}

std::string TuioSink::describe() const { return "udp://" + impl_->spec; }

int64_t TuioSink::bundles_sent() const { return impl_->sent; }

std::unique_ptr<EventSink> make_tuio_sink(const std::string& host_port) {
  return std::make_unique<TuioSink>(parse_tuio_target(host_port));
}

}  // namespace handsight
