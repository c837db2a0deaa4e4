#pragma once
// TUIO 1.1 cursors (/tuio/2Dcur) over OSC/UDP, so existing TUIO clients (reacTIVision's client
// libraries, TUIO simulators, multi-touch toolkits) read Handsight's touches unchanged.
//
// Per written frame, one OSC bundle (time tag "immediately") holding, in this order:
//   /tuio/2Dcur source handsight@HOSTNAME
//   /tuio/2Dcur alive S...            the session ids of every touch that is down, ascending
//   /tuio/2Dcur set S x y X Y m       one per alive touch (a full update, robust to lost packets):
//                                     x y = screen / data.screen_size in [0, 1]; X Y = velocity in
//                                     those units per second (from the frame times); m = change of
//                                     speed per second
//   /tuio/2Dcur fseq F                strictly increasing: frame index + 1 when that increases
// Session ids: each touch_down starts a new session (a counter from 1); the touch id keeps it until
// its touch_up, after which it leaves `alive`. A touch that goes down and up within one frame is
// alive in that frame's bundle (so a quick tap is not lost) and gone from the next. A touch_move of a
// touch never seen down starts a session. Touch events without `screen` or `data.screen_size` are
// skipped (logged once). Frames: a bundle every frame while a touch is alive or something changed;
// once nothing is alive one empty bundle (alive + fseq) is sent and then quiet frames are skipped
// until the next touch (TUIO clients remove cursors from `alive`, so nothing is lost). close()
// sends an empty `alive` when touches are still down, so clients never keep a stuck cursor.
// Send failures (no client listening is normal for UDP) never stop the run; the first is logged.
#include <cstdint>
#include <memory>
#include <string>

#include "handsight/core/sink.hpp"

namespace handsight {

/// Where the bundles go (IPv4 host name or address, UDP port).
struct TuioTarget {
  std::string host = "127.0.0.1";
  unsigned short port = 3333;
};

/// "HOST:PORT", "HOST" (port 3333), ":PORT" (host 127.0.0.1) or "" (127.0.0.1:3333).
/// Throws InputError naming the string for an empty or non-numeric port, or one outside 1-65535.
TuioTarget parse_tuio_target(const std::string& host_port);

class TuioSink final : public EventSink {
 public:
  /// Throws SinkError naming the host when it cannot be resolved or no UDP socket can be made.
  explicit TuioSink(const TuioTarget& target);
  ~TuioSink() override;
  TuioSink(const TuioSink&) = delete;
  TuioSink& operator=(const TuioSink&) = delete;
  void write(const FrameEvents& f) override;
  void close() override;
  /// "udp://HOST:PORT".
  std::string describe() const override;
  /// Bundles sent so far (whether or not anyone received them).
  int64_t bundles_sent() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// parse_tuio_target + TuioSink. Throws InputError / SinkError naming the string.
std::unique_ptr<EventSink> make_tuio_sink(const std::string& host_port);

}  // namespace handsight
