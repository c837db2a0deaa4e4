#pragma once
// Stages: the steps an app is composed of. A stage has a name, typed options (its own
// OptionSchema), `process` from a typed input to a typed output, its own time per call, and
// can draw a debug picture of what it did on the last frame. The app calls `run`, which
// times the call, so `handsight bench APP` and the studio see every stage's cost and picture
// without special code.
//
// Threading: a stage is used from one thread (the processing thread), frames in order.
// Ownership: a stage owns its scratch buffers (no allocation per frame once warm); inputs are
// borrowed for the call only.
#include <array>
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace handsight {

/// Durations of a stage's recent calls (the last kWindow, no allocation per call).
class StageClock {
 public:
  static constexpr size_t kWindow = 4096;
  void add(double ms) {
    window_[static_cast<size_t>(calls_ % kWindow)] = static_cast<float>(ms);
    ++calls_;
    last_ms_ = ms;
  }
  int64_t calls() const { return calls_; }
  double last_ms() const { return last_ms_; }
  /// Quantile q (0..1) of the durations in the window, ms; 0 before the first call.
  double quantile_ms(double q) const;
  double median_ms() const { return quantile_ms(0.5); }
  void reset() { calls_ = 0, last_ms_ = 0; }

 private:
  std::array<float, kWindow> window_{};
  int64_t calls_ = 0;
  double last_ms_ = 0;
};

class Stage {
 public:
  explicit Stage(std::string name) : name_(std::move(name)) {}
  virtual ~Stage() = default;
  Stage(const Stage&) = delete;
  Stage& operator=(const Stage&) = delete;
  Stage(Stage&&) = default;
  Stage& operator=(Stage&&) = default;

  const std::string& name() const { return name_; }
  const StageClock& clock() const { return clock_; }
  /// What the stage did on the last frame, drawn over (or beside) `frame` into `out`; leaves
  /// `out` empty when the stage has nothing to show.
  virtual void draw_debug(const cv::Mat& frame, cv::Mat& out) const { out.release(); }

 protected:
  /// Times one call into this stage's clock (for stages whose process() is not run() shaped).
  class Timed {
   public:
    explicit Timed(Stage& s) : s_(s), t0_(std::chrono::steady_clock::now()) {}
    ~Timed() {
      s_.clock_.add(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0_).count());
    }
    Timed(const Timed&) = delete;
    Timed& operator=(const Timed&) = delete;

   private:
    Stage& s_;
    std::chrono::steady_clock::time_point t0_;
  };

 private:
  std::string name_;
  StageClock clock_;
};

/// A stage with one typed input and one typed output.
template <class In, class Out>
class StageOf : public Stage {
 public:
  using Input = In;
  using Output = Out;
  using Stage::Stage;
  /// Processes one frame's input and times the call.
  void run(const In& in, Out& out) {
    Timed t(*this);
    process(in, out);
  }

 protected:
  virtual void process(const In& in, Out& out) = 0;
};

/// Per-stage timing of a composition, for reports: {name, calls, median_ms, p90_ms}.
struct StageTime {
  std::string name;
  int64_t calls = 0;
  double median_ms = 0, p90_ms = 0;
};
std::vector<StageTime> stage_times(const std::vector<const Stage*>& stages);

}  // namespace handsight
