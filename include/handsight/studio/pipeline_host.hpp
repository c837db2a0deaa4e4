#pragma once
// Runs one app on one source for the studio, through the same AppRunner as `handsight run`,
// on a thread of its own, and keeps running: a source that ends (a video, a sim: scene) starts
// again, and the app or source or options can be switched while it runs (the current run is
// cancelled, a new runner made). What the studio shows comes out through the Observer:
// frames into a latest-frame slot the browser side reads at its own pace, events and stage
// timings as they happen. The pipeline never waits for a browser.
//
// Threading: start/stop/restart and the query methods from any thread (they serialise);
// the Observer is called from the pipeline's threads.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "handsight/core/app.hpp"
#include "handsight/core/sink.hpp"

namespace handsight {
class AppRunner;
}

namespace handsight::studio {

/// What to run: the app, its source, its option overrides (on top of the config file).
struct RunChoice {
  std::string app;
  std::string source;  ///< empty = the app's default source
  std::string config_file;
  std::map<std::string, std::string> overrides;  ///< key -> value, as --set
  std::string calibration;
};

/// The newest frame, for whoever looks next (older ones are simply replaced).
struct StudioFrame {
  uint64_t seq = 0;  ///< increases with every frame published
  int64_t index = -1;
  double t = 0;
  cv::Mat shown;  ///< annotated picture, a stage's debug picture, or the frame itself
  cv::Mat raw;    ///< the source's colour frame (own copy)
  cv::Mat right;  ///< a stereo source's right image (own copy; empty otherwise)
};

class FrameSlot {
 public:
  void put(StudioFrame f);
  /// Waits until a frame newer than `after` exists (or `stop` is set / timeout); copies it.
  bool wait_newer(uint64_t after, StudioFrame& out, const std::atomic<bool>& stop, int timeout_ms = 200);
  /// The latest frame (seq 0 when none yet).
  StudioFrame latest() const;

 private:
  mutable std::mutex m_;
  std::condition_variable cv_;
  StudioFrame f_;
};

class PipelineHost {
 public:
  struct Observer {
    std::function<void(const FrameEvents&)> on_events;       ///< output thread
    std::function<void(const nlohmann::json&)> on_stats;     ///< processing thread, twice a second
    std::function<void(const nlohmann::json&)> on_status;    ///< started / failed / restarted
    /// Before a runner is made: may add keys the app needs on this source (the desk's screen
    /// calibration on the simulator). Throws Error to refuse the choice.
    std::function<void(RunChoice&)> prepare;
  };
  explicit PipelineHost(Observer observer);
  ~PipelineHost();

  /// Makes a runner for `choice` (checking the options and opening the source) and runs it.
  /// On failure the previous choice is started again and the error is thrown (InputError /
  /// SourceError / Error with the runner's message).
  void start(const RunChoice& choice);
  void stop();
  RunChoice choice() const;
  /// The running app's spec (nullptr when none is running).
  const AppSpec* spec() const;
  /// Sends one line to the running app's control channel; the reply line.
  std::string control(const std::string& line);
  /// Which stage's debug picture to show instead of the annotated frame ("" = annotated).
  void show_stage(const std::string& name);
  std::string shown_stage() const;
  /// The running source's calibration (the simulator's, or --calibration; may be empty).
  SourceCalibration source_calibration() const;
  /// Names of the running app's stages, in order.
  std::vector<std::string> stage_names() const;
  FrameSlot& frames() { return frames_; }
  const FrameSlot& frames() const { return frames_; }
  /// Pacing: a file or simulator source plays at its own fps (a camera paces itself).
  void set_real_time(bool on) { real_time_ = on; }

  /// Changes option overrides (value = set, nullopt = back to the default) the running app
  /// takes live: every key must be marked live in its table. The app re-reads them on its
  /// processing thread before its next frame (App::apply_live_options); this waits until it
  /// has (at most `wait_ms`), and then the choice holds them (a later restart keeps them).
  /// Throws InputError for a key that is not live or a bad value (nothing changes), Error when
  /// no app runs or it took no frame in time (the change is then withdrawn).
  void apply_live(const std::map<std::string, std::optional<std::string>>& changes, int wait_ms = 5000);

  /// The running source's controls with their values (empty when it has none / nothing runs).
  std::vector<SourceControl> camera_controls() const;
  /// Sets a control on the running source (Source::set_control's checks and errors); the value
  /// is remembered for this source, so the runners made after it (an option change, the
  /// source's end) get it too. Returns the value the source holds.
  double set_camera_control(const std::string& name, double value);
  /// The controls set on the current source so far (name -> value); cleared when the source changes.
  std::map<std::string, double> camera_settings() const;

 private:
  void run_loop(std::shared_ptr<AppRunner> runner, RunChoice choice);
  std::unique_ptr<AppRunner> make_runner(RunChoice& choice);
  void stop_locked();
  void set_running(const RunChoice& choice, const AppSpec* spec);
  std::shared_ptr<AppRunner> runner() const;
  /// The source `choice` runs on ("" = its app's default, spelt out).
  static std::string effective_source(const RunChoice& choice);
  /// Processing thread, between frames: a waiting live change applied to `app`.
  void take_live_change(App& app);

  Observer obs_;
  mutable std::mutex m_;  ///< guards runner_, thread_; held through a whole start (seconds)
  mutable std::mutex running_m_;  ///< guards choice_ and spec_ only: hello() never waits for a start
  const AppSpec* spec_ = nullptr;
  SourceCalibration calibration_;  ///< guarded by running_m_
  std::shared_ptr<AppRunner> runner_;
  RunChoice choice_;
  std::thread thread_;
  std::atomic<bool> cancel_{false};
  mutable std::mutex stage_m_;
  std::string stage_;
  std::vector<std::string> stage_names_;
  FrameSlot frames_;
  std::atomic<bool> real_time_{true};
  std::atomic<uint64_t> seq_{0};

  /// How a live change went: the error travels as text, never as an exception object
  /// (one shared between threads is freed under libsupc++'s own reference count, which
  /// ThreadSanitizer cannot see: a reported race in CI, session 14).
  struct LiveOutcome {
    bool ok = true;
    bool input_error = false;  ///< the app refused a value (InputError), else another Error
    std::string message;
  };
  /// A live option change handed to the processing thread.
  struct LiveChange {
    Config config;  ///< file + the new overrides
    std::map<std::string, std::string> overrides;
    std::promise<LiveOutcome> done;  ///< set once applied or refused
  };
  std::mutex live_m_;
  std::shared_ptr<LiveChange> live_;  ///< waiting for the processing thread; guarded by live_m_

  mutable std::mutex camera_m_;
  std::string camera_source_;                  ///< which source camera_settings_ belong to
  std::map<std::string, double> camera_settings_;  ///< guarded by camera_m_
};

}  // namespace handsight::studio
