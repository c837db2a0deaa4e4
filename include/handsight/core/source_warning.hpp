#pragma once
// Non-fatal faults a source reports while it keeps going (a camera unplugged and back, a
// truncated video, a missing depth frame, a stereo pair resynchronised). The pipeline turns
// each into a `warning` event, a rate-limited log line and a count in the run summary.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace handsight {

/// One fault a source survived. `kind` is a stable machine name (README "Reliability"
/// lists them: camera_lost, camera_back, stalled, frame_size_changed, video_truncated,
/// image_corrupt, depth_frame_missing, depth_frame_corrupt, stereo_drift); `message` names
/// the source and the reason for people.
struct SourceWarning {
  std::string kind;
  std::string message;
  int64_t frame = -1;  ///< the source's frame index it concerns (-1 = none)
};

/// The warnings a source has raised and nobody has taken yet. Bounded: a source read by
/// something that never calls take_warnings() (a calibration loop) must not grow for a week;
/// past `capacity` the newest are counted, not kept, and take() reports how many were lost.
/// Threading: the thread that calls Source::read().
class SourceWarningBuffer {
 public:
  explicit SourceWarningBuffer(size_t capacity = 256) : capacity_(capacity ? capacity : 1) {}
  void add(std::string kind, std::string message, int64_t frame = -1);
  void add(SourceWarning w);
  /// Appends everything pending to `out` (in order) and empties the buffer.
  void take_into(std::vector<SourceWarning>& out);
  std::vector<SourceWarning> take();
  bool empty() const { return pending_.empty() && overflow_ == 0; }

 private:
  size_t capacity_;
  std::vector<SourceWarning> pending_;
  int64_t overflow_ = 0;  ///< warnings not kept since the last take
};

/// Log and event rate limit for warnings of one kind: the first `first` are reported, then
/// every `every`-th (a camera that flaps all week must not fill the disk). The counts stay
/// exact either way.
struct WarningRateLimit {
  int64_t first = 20;
  int64_t every = 1000;
};

/// Counts warnings per kind and says which of them to report under a WarningRateLimit.
class WarningTally {
 public:
  explicit WarningTally(WarningRateLimit limit = {}) : limit_(limit) {}
  /// Counts one warning of `kind`; true when it is to be reported (logged, sent as an event).
  bool count(const std::string& kind);
  int64_t total() const { return total_; }
  /// How many of `kind` so far (0 for a kind never seen).
  int64_t of(const std::string& kind) const;
  const std::map<std::string, int64_t>& by_kind() const { return by_kind_; }

 private:
  WarningRateLimit limit_;
  int64_t total_ = 0;
  std::map<std::string, int64_t> by_kind_;
};

}  // namespace handsight
