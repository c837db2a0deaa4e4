#pragma once
// A live source that survives its device: on a failure it warns, reopens with exponential
// back-off and warns again when the device is back; a frame of another size is warned about
// and brought back to the first frame's size, so the stages never see a size change.
// open_source() wraps camera:N in one (camera:N?resilient=0 opts out).
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "handsight/core/source.hpp"

namespace handsight {

struct ResilienceConfig {
  double initial_backoff_seconds = 0.5;  ///< wait before the first reopen attempt
  double backoff_factor = 2.0;           ///< each failed attempt multiplies the wait
  double max_backoff_seconds = 10.0;     ///< the wait never grows past this
  int max_attempts = -1;                 ///< reopen attempts per outage; -1 = for ever
  /// A live source's frame arriving more than this after the previous one is warned about
  /// (`stalled`; the device is not reopened, it is delivering again); 0 = off.
  double stall_seconds = 2.0;
  /// What to do with a frame whose size differs from the first frame's.
  enum class OnSizeChange { Resize, Drop, Fail };
  OnSizeChange on_size_change = OnSizeChange::Resize;

  /// From source options: reconnect_initial=S, reconnect_factor=F, reconnect_max=S,
  /// reconnect_attempts=N, stall=S, on_resize=resize|drop|fail. Throws InputError naming the
  /// option for a value out of range.
  static ResilienceConfig from_spec(const SourceSpec& spec);
};

/// Time as the wrapper sees it: seconds on a steady clock, and a sleep. Tests give a fake
/// clock so back-off and stalls are checked without waiting.
struct ResilienceClock {
  std::function<double()> now;
  std::function<void(double seconds)> sleep;
  static ResilienceClock steady();
};

class ResilientSource final : public Source {
 public:
  using Opener = std::function<std::unique_ptr<Source>()>;
  /// Opens the device once now: a device that is not there at the start is an error
  /// (SourceError from `open`), a mistake to report at once rather than wait for.
  ResilientSource(std::string name, Opener open, ResilienceConfig config = {},
                  ResilienceClock clock = ResilienceClock::steady());
  /// Frames numbered from 0 without a break across reopens, timestamps increasing (a reopened
  /// device restarts its own clock). A SourceError (or cv::Exception) from the device is a
  /// loss: reopened. Throws SourceError when max_attempts reopens failed; returns false when
  /// interrupted while waiting, or when the device itself says its stream ended.
  bool read(Frame& out) override;
  SourceInfo info() const override;
  std::vector<SourceControl> controls() const override;
  double set_control(const std::string& name, double value) override;
  std::vector<SourceWarning> take_warnings() override;
  /// Kept for the back-off waits and passed on to the device (now and after each reopen).
  void set_interrupt(std::function<bool()> interrupted) override;

  int64_t reconnects() const { return reconnects_; }  ///< outages survived

 private:
  bool interrupted() const { return interrupted_ && interrupted_(); }
  /// Sleeps `seconds` on the clock in short slices; false when interrupted.
  bool wait(double seconds);
  /// The device now (null while it is away); controls() calls it from another thread.
  std::shared_ptr<Source> current() const;
  void replace(std::shared_ptr<Source> s);
  /// Reopens the device, waiting the growing back-off before each attempt; false when
  /// interrupted. Throws SourceError after max_attempts in this outage.
  bool reconnect();
  /// Brings `f` to the first frame's size; false when the frame is to be dropped.
  bool fit_size(Frame& f);

  std::string name_;
  Opener open_;
  ResilienceConfig cfg_;
  ResilienceClock clock_;
  mutable std::mutex inner_m_;     ///< guards inner_ itself (read() swaps it, controls() borrows it)
  std::shared_ptr<Source> inner_;
  SourceInfo info_;
  SourceWarningBuffer warnings_;
  std::function<bool()> interrupted_;
  cv::Size first_size_;     ///< 0x0 until the first frame
  bool size_off_ = false;   ///< the last frame's size differed from the first's (warned once a run)
  int64_t index_ = 0;       ///< next frame number given out
  double last_frame_at_ = -1;  ///< clock time of the last frame (-1: none yet)
  double last_timestamp_ = -1; ///< timestamp given with the last frame
  double ts_offset_ = 0;       ///< added to the device's timestamps (reopens restart them)
  bool rebase_ = false;        ///< the next frame sets ts_offset_ afresh (just reopened)
  bool in_outage_ = false;     ///< lost, and no frame delivered since
  double outage_start_ = 0;    ///< clock time of the loss
  int outage_attempts_ = 0;    ///< reopen attempts in this outage
  double next_delay_ = 0;      ///< the wait before the next attempt
  std::string outage_why_, last_reason_;  ///< what lost it; what the last attempt said
  double outage_seconds_ = 0;  ///< how long the last outage lasted
  int64_t reconnects_ = 0;
};

}  // namespace handsight
