#include "handsight/studio/pipeline_host.hpp"

#include <algorithm>
#include <chrono>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "handsight/apps/registry.hpp"
#include "handsight/apps/runner.hpp"
#include "handsight/core/error.hpp"

namespace handsight::studio {

void FrameSlot::put(StudioFrame f) {
  {
    std::lock_guard<std::mutex> lock(m_);
    f_ = std::move(f);
  }
  cv_.notify_all();
}

bool FrameSlot::wait_newer(uint64_t after, StudioFrame& out, const std::atomic<bool>& stop, int timeout_ms) {
  std::unique_lock<std::mutex> lock(m_);
  if (!cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] { return f_.seq > after || stop; })) return false;
  if (f_.seq <= after) return false;
  out = f_;  // Mats are shared, not copied: the host never writes into a published Mat
  return true;
}

StudioFrame FrameSlot::latest() const {
  std::lock_guard<std::mutex> lock(m_);
  return f_;
}

namespace {
/// Hands each frame's events to the studio (the runner's sinks get whole frames).
class ObserverSink final : public EventSink {
 public:
  explicit ObserverSink(std::function<void(const FrameEvents&)> f) : f_(std::move(f)) {}
  void write(const FrameEvents& f) override {
    if (f_) f_(f);
  }
  std::string describe() const override { return "studio"; }

 private:
  std::function<void(const FrameEvents&)> f_;
};

using Clock = std::chrono::steady_clock;
}  // namespace

PipelineHost::PipelineHost(Observer observer) : obs_(std::move(observer)) {}

PipelineHost::~PipelineHost() { stop(); }

std::unique_ptr<AppRunner> PipelineHost::make_runner(RunChoice& choice) {
  const AppSpec* spec = find_app(choice.app);
  if (!spec) {
    std::string names;
    for (const auto& a : app_specs()) names += (names.empty() ? "" : ", ") + a.name;
    throw InputError("unknown app '" + choice.app + "' (apps: " + names + ")");
  }
  if (obs_.prepare) obs_.prepare(choice);
  Config config = choice.config_file.empty() ? Config() : Config::load(choice.config_file);
  for (const auto& [k, v] : choice.overrides) config.set_override(k, v);
  auto runner = std::make_unique<AppRunner>(*spec, RunSetup{choice.source, std::move(config), choice.calibration});
  runner->add_sink(std::make_unique<ObserverSink>(obs_.on_events));
  // The camera controls set on this source before: a new runner opens the source anew.
  std::map<std::string, double> controls;
  {
    std::lock_guard<std::mutex> lock(camera_m_);
    if (camera_source_ == effective_source(choice)) controls = camera_settings_;
  }
  for (const auto& [name, value] : controls) {
    try {
      runner->source().set_control(name, value);
    } catch (const Error& e) {
      spdlog::warn("studio: camera control {} = {} not set again: {}", name, value, e.what());
    }
  }
  return runner;
}

std::string PipelineHost::effective_source(const RunChoice& choice) {
  if (!choice.source.empty()) return choice.source;
  const AppSpec* spec = find_app(choice.app);
  return spec ? spec->default_source : "";
}

std::shared_ptr<AppRunner> PipelineHost::runner() const {
  std::lock_guard<std::mutex> lock(m_);
  return runner_;
}

void PipelineHost::apply_live(const std::map<std::string, std::optional<std::string>>& changes, int wait_ms) {
  const std::shared_ptr<AppRunner> r = runner();
  const AppSpec* sp = spec();
  if (!r || !sp) throw Error("no app is running");
  const std::vector<OptionInfo> rows = sp->options ? sp->options() : std::vector<OptionInfo>{};
  RunChoice next = choice();
  for (const auto& [key, value] : changes) {
    const std::string& name = key;  // clang before 16 cannot capture a structured binding
    const auto row = std::find_if(rows.begin(), rows.end(), [&](const OptionInfo& o) { return o.key == name; });
    if (row == rows.end()) throw InputError(next.app + ": unknown option '" + key + "'");
    if (!row->live) throw InputError(next.app + ": " + key + " is not taken while running (the app must restart)");
    if (value)
      next.overrides[key] = *value;
    else
      next.overrides.erase(key);
  }
  auto change = std::make_shared<LiveChange>();
  change->config = next.config_file.empty() ? Config() : Config::load(next.config_file);
  for (const auto& [k, v] : next.overrides) change->config.set_override(k, v);
  change->overrides = next.overrides;
  std::future<LiveOutcome> done = change->done.get_future();
  {
    std::lock_guard<std::mutex> lock(live_m_);
    if (live_) throw Error("another live change is still waiting for the app");
    live_ = change;
  }
  if (done.wait_for(std::chrono::milliseconds(wait_ms)) != std::future_status::ready) {
    std::lock_guard<std::mutex> lock(live_m_);
    if (live_ == change) {  // not taken: withdrawn, nothing changed
      live_.reset();
      throw Error(fmt::format("{} took no frame in {:.1f} s: the change was not applied", next.app, wait_ms / 1000.0));
    }
  }
  // Being applied or applied: its outcome (the app's InputError for a bad value).
  const LiveOutcome outcome = done.get();
  if (outcome.ok) return;
  if (outcome.input_error) throw InputError(outcome.message);
  throw Error(outcome.message);
}

void PipelineHost::take_live_change(App& app) {
  std::shared_ptr<LiveChange> c;
  {
    std::lock_guard<std::mutex> lock(live_m_);
    c.swap(live_);
  }
  if (!c) return;
  try {
    app.apply_live_options(c->config);
    {
      // Before anyone hears of it: a runner made from here on (the source's end) has it too.
      std::lock_guard<std::mutex> lock(running_m_);
      choice_.overrides = c->overrides;
    }
    c->done.set_value(LiveOutcome{});
  } catch (const InputError& e) {
    c->done.set_value(LiveOutcome{false, true, e.what()});
  } catch (const std::exception& e) {
    c->done.set_value(LiveOutcome{false, false, e.what()});
  } catch (...) {
    c->done.set_value(LiveOutcome{false, false, "the app failed to apply the change (unknown error)"});
  }
}

std::vector<SourceControl> PipelineHost::camera_controls() const {
  const std::shared_ptr<AppRunner> r = runner();
  return r ? r->source().controls() : std::vector<SourceControl>{};
}

double PipelineHost::set_camera_control(const std::string& name, double value) {
  const std::shared_ptr<AppRunner> r = runner();
  if (!r) throw Error("no app is running: no camera to set");
  const std::string source = effective_source(choice());
  const double held = r->source().set_control(name, value);  // checks name and value first
  std::lock_guard<std::mutex> lock(camera_m_);
  if (camera_source_ != source) {
    camera_settings_.clear();
    camera_source_ = source;
  }
  camera_settings_[name] = held;
  return held;
}

std::map<std::string, double> PipelineHost::camera_settings() const {
  const std::string source = effective_source(choice());
  std::lock_guard<std::mutex> lock(camera_m_);
  return camera_source_ == source ? camera_settings_ : std::map<std::string, double>{};
}

void PipelineHost::start(const RunChoice& wanted) {
  std::lock_guard<std::mutex> lock(m_);
  const RunChoice previous = choice();
  const bool had_previous = runner_ != nullptr;
  stop_locked();
  RunChoice choice = wanted;
  std::shared_ptr<AppRunner> runner;
  try {
    runner = make_runner(choice);
  } catch (const std::exception& e) {
    if (had_previous) {  // keep the studio showing something: the last choice that worked
      RunChoice back = previous;
      try {
        runner_ = make_runner(back);
        set_running(back, &runner_->spec());
        cancel_ = false;
        thread_ = std::thread(&PipelineHost::run_loop, this, runner_, back);
      } catch (const std::exception& e2) {
        spdlog::error("studio: could not restart {} either: {}", previous.app, e2.what());
      }
    }
    throw;
  }
  runner_ = runner;
  set_running(choice, &runner->spec());
  cancel_ = false;
  thread_ = std::thread(&PipelineHost::run_loop, this, runner, choice);
}

void PipelineHost::stop() {
  std::lock_guard<std::mutex> lock(m_);
  stop_locked();
}

void PipelineHost::stop_locked() {
  cancel_ = true;
  if (thread_.joinable()) {
    // The loop takes m_ to swap runners; it only tries, so joining under the lock is safe.
    thread_.join();
  }
  runner_.reset();
  set_running(choice(), nullptr);
}

RunChoice PipelineHost::choice() const {
  std::lock_guard<std::mutex> lock(running_m_);
  return choice_;
}

const AppSpec* PipelineHost::spec() const {
  std::lock_guard<std::mutex> lock(running_m_);
  return spec_;
}

void PipelineHost::set_running(const RunChoice& choice, const AppSpec* spec) {
  std::lock_guard<std::mutex> lock(running_m_);
  choice_ = choice;
  spec_ = spec;
  std::shared_ptr<AppRunner> r = runner_;  // callers hold m_
  calibration_ = r && spec ? (choice.calibration.empty() ? r->source_info().calibration
                                                          : SourceCalibration::load(choice.calibration))
                           : SourceCalibration{};
}

SourceCalibration PipelineHost::source_calibration() const {
  std::lock_guard<std::mutex> lock(running_m_);
  return calibration_;
}

std::string PipelineHost::control(const std::string& line) {
  std::shared_ptr<AppRunner> r;
  {
    std::lock_guard<std::mutex> lock(m_);
    r = runner_;
  }
  if (!r) return R"({"ok":false,"error":"no app is running"})";
  return r->control().handle(line);
}

void PipelineHost::show_stage(const std::string& name) {
  std::lock_guard<std::mutex> lock(stage_m_);
  if (!name.empty() && std::find(stage_names_.begin(), stage_names_.end(), name) == stage_names_.end())
    throw InputError("no stage '" + name + "' in this app");
  stage_ = name;
}

std::string PipelineHost::shown_stage() const {
  std::lock_guard<std::mutex> lock(stage_m_);
  return stage_;
}

std::vector<std::string> PipelineHost::stage_names() const {
  std::lock_guard<std::mutex> lock(stage_m_);
  return stage_names_;
}

void PipelineHost::run_loop(std::shared_ptr<AppRunner> runner, RunChoice choice) {
  for (int round = 0; !cancel_; ++round) {
    if (round > 0) {  // the source ended: the same choice again from the start
      {
        std::lock_guard<std::mutex> lock(running_m_);
        choice.overrides = choice_.overrides;  // with the live changes made meanwhile
      }
      try {
        auto next = std::shared_ptr<AppRunner>(make_runner(choice));
        std::unique_lock<std::mutex> lock(m_, std::try_to_lock);
        // stop() holds m_ while it waits for this thread: never block on it here.
        while (!lock.owns_lock() && !cancel_) {
          std::this_thread::sleep_for(std::chrono::milliseconds(5));
          lock.try_lock();
        }
        if (cancel_) return;
        runner_ = next;
        runner = next;
      } catch (const std::exception& e) {
        if (obs_.on_status) obs_.on_status({{"state", "failed"}, {"app", choice.app}, {"error", e.what()}});
        return;
      }
    }
    const SourceInfo info = runner->source_info();
    {
      std::lock_guard<std::mutex> lock(stage_m_);
      stage_names_.clear();
      for (const Stage* s : runner->app().stages()) stage_names_.push_back(s->name());
      if (std::find(stage_names_.begin(), stage_names_.end(), stage_) == stage_names_.end()) stage_.clear();
    }
    if (obs_.on_status)
      obs_.on_status({{"state", "running"},
                      {"app", choice.app},
                      {"source", info.spec},
                      {"kind", info.kind},
                      {"live", info.live},
                      {"fps", info.fps},
                      {"round", round}});
    const bool paced = !info.live && real_time_ && info.fps > 0;
    const auto t0 = Clock::now();
    int64_t shown = 0;
    auto last_stats = Clock::now();
    int64_t frames_since_stats = 0;
    App& app = runner->app();
    PipelineOptions opt;
    opt.progress = false;
    opt.cancel = &cancel_;
    opt.on_processed = [&](const Frame& f, AppOutput& out) {
      // Processing thread: stages are quiescent here, so their pictures and clocks may be read
      // and the app may take a live option change before its next frame.
      take_live_change(app);
      std::string stage;
      {
        std::lock_guard<std::mutex> lock(stage_m_);
        stage = stage_;
      }
      if (!stage.empty())
        for (const Stage* s : app.stages())
          if (s->name() == stage) {
            cv::Mat pic;
            s->draw_debug(f.color, pic);
            if (!pic.empty()) out.annotated = pic;
          }
      ++frames_since_stats;
      const auto now = Clock::now();
      const double dt = std::chrono::duration<double>(now - last_stats).count();
      if (dt >= 0.5 && obs_.on_stats) {
        nlohmann::json stages = nlohmann::json::array();
        for (const Stage* s : app.stages())
          stages.push_back({{"name", s->name()},
                            {"last_ms", s->clock().last_ms()},
                            {"median_ms", s->clock().median_ms()},
                            {"calls", s->clock().calls()}});
        obs_.on_stats({{"type", "stats"},
                       {"frame", f.index},
                       {"fps", frames_since_stats / dt},
                       {"source_fps", info.fps},
                       {"stages", std::move(stages)}});
        last_stats = now;
        frames_since_stats = 0;
      }
    };
    opt.on_output = [&](const Frame& f, const AppOutput& out) {
      StudioFrame sf;
      sf.seq = ++seq_;
      sf.index = f.index;
      sf.t = f.timestamp;
      if (!f.color.empty()) sf.raw = f.color.clone();
      if (!f.right.empty()) sf.right = f.right.clone();
      sf.shown = out.annotated.empty() ? sf.raw : out.annotated.clone();
      frames_.put(std::move(sf));
      if (!paced) return;
      // A recording plays at its own rate, as a person watching it expects (and the sim's
      // drags take the time they would on a desk); a camera needs no pacing.
      ++shown;
      const auto due = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(shown / info.fps));
      while (!cancel_ && Clock::now() < due) std::this_thread::sleep_for(std::min<Clock::duration>(due - Clock::now(), std::chrono::milliseconds(20)));
    };
    try {
      runner->run(opt);
    } catch (const std::exception& e) {
      spdlog::error("studio: {}", e.what());
      if (obs_.on_status) obs_.on_status({{"state", "failed"}, {"app", choice.app}, {"error", e.what()}});
      return;
    }
  }
}

}  // namespace handsight::studio
