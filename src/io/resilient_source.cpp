// ResilientSource: reopen with back-off, warn about stalls and size changes (issue 17).
#include "handsight/io/resilient_source.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"
#include "handsight/core/log.hpp"

namespace handsight {

ResilienceConfig ResilienceConfig::from_spec(const SourceSpec& spec) {
  ResilienceConfig c;
  const std::string who = spec.scheme + ":" + spec.arg;
  auto bad = [&](const std::string& key, const std::string& want) {
    return InputError(who + ": option " + key + "=" + spec.option(key, "") + " " + want);
  };
  c.initial_backoff_seconds = spec.option_number("reconnect_initial", c.initial_backoff_seconds);
  if (!(c.initial_backoff_seconds > 0 && c.initial_backoff_seconds <= 3600))
    throw bad("reconnect_initial", "must be in (0, 3600] seconds");
  c.backoff_factor = spec.option_number("reconnect_factor", c.backoff_factor);
  if (!(c.backoff_factor >= 1 && c.backoff_factor <= 100)) throw bad("reconnect_factor", "must be in [1, 100]");
  c.max_backoff_seconds = spec.option_number("reconnect_max", c.max_backoff_seconds);
  if (!(c.max_backoff_seconds >= c.initial_backoff_seconds && c.max_backoff_seconds <= 3600))
    throw bad("reconnect_max", "must be in [reconnect_initial, 3600] seconds");
  const double attempts = spec.option_number("reconnect_attempts", c.max_attempts);
  if (!(attempts == -1 || (attempts >= 1 && attempts <= 1e9 && attempts == std::floor(attempts))))
    throw bad("reconnect_attempts", "must be -1 (for ever) or a whole number >= 1");
  c.max_attempts = static_cast<int>(attempts);
  c.stall_seconds = spec.option_number("stall", c.stall_seconds);
  if (!(c.stall_seconds >= 0 && c.stall_seconds <= 3600)) throw bad("stall", "must be in [0, 3600] seconds (0 = off)");
  const std::string r = spec.option("on_resize", "resize");
  if (r == "resize")
    c.on_size_change = OnSizeChange::Resize;
  else if (r == "drop")
    c.on_size_change = OnSizeChange::Drop;
  else if (r == "fail")
    c.on_size_change = OnSizeChange::Fail;
  else
    throw bad("on_resize", "must be resize, drop or fail");
  return c;
}

ResilienceClock ResilienceClock::steady() {
  return {[] { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); },
          [](double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }};
}

ResilientSource::ResilientSource(std::string name, Opener open, ResilienceConfig config, ResilienceClock clock)
    : name_(std::move(name)), open_(std::move(open)), cfg_(config), clock_(std::move(clock)) {
  inner_ = open_();
  info_ = inner_->info();
}

std::shared_ptr<Source> ResilientSource::current() const {
  std::lock_guard<std::mutex> lk(inner_m_);
  return inner_;
}

void ResilientSource::replace(std::shared_ptr<Source> s) {
  std::lock_guard<std::mutex> lk(inner_m_);
  inner_ = std::move(s);
}

bool ResilientSource::read(Frame& out) {
  for (;;) {
    if (interrupted()) return false;
    if (!inner_) {  // an earlier reconnect was interrupted: go on with it before reading
      if (!reconnect()) return false;
      continue;
    }
    std::string why;
    Frame f;
    bool got = false;
    try {
      got = inner_->read(f);
    } catch (const SourceError& e) {
      why = e.what();
    } catch (const cv::Exception& e) {  // OpenCV's backend failing under an unplugged device
      why = e.what();
    }
    for (auto& w : inner_->take_warnings()) warnings_.add(std::move(w));
    // A device that fails throws (CameraSource after its failed grabs); false is the end the
    // source itself declares, which reopening would only repeat.
    if (!got && why.empty()) return false;
    if (!got) {
      if (!in_outage_) {
        in_outage_ = true;
        outage_start_ = clock_.now();
        outage_attempts_ = 0;
        next_delay_ = cfg_.initial_backoff_seconds;
        outage_why_ = why;
        warnings_.add("camera_lost", name_ + ": " + why + "; reopening with back-off", index_);
      } else {
        // Opened but failed before a frame: the same outage, the back-off goes on growing
        // (a half-present USB device must not be hammered every 0.5 s).
        spdlog::debug("{}: reopened, but failed before a frame: {}", name_, why);
      }
      last_reason_ = why;
      replace(nullptr);
      if (!reconnect()) return false;
      continue;
    }
    const double now = clock_.now();
    const bool back = in_outage_;  // the first frame after an outage: the device is back
    // After an outage the gap is the outage, reported as camera_lost / camera_back.
    // Live only: a file's frames wait for the stages (Block queues), which is not a stall.
    if (info_.live && cfg_.stall_seconds > 0 && last_frame_at_ >= 0 && !back &&
        now - last_frame_at_ > cfg_.stall_seconds)
      warnings_.add("stalled",
                    fmt::format("{}: no frame for {:.1f} s (more than stall={} s); delivering again", name_,
                                now - last_frame_at_, cfg_.stall_seconds),
                    index_);
    last_frame_at_ = now;
    if (back) {
      in_outage_ = false;
      rebase_ = true;
      outage_seconds_ = now - outage_start_;
      ++reconnects_;
      warnings_.add("camera_back",
                    fmt::format("{}: back after {} reopen attempt{}, {:.1f} s away", name_, outage_attempts_,
                                outage_attempts_ == 1 ? "" : "s", outage_seconds_),
                    index_);
    }
    if (!fit_size(f)) continue;
    if (rebase_) {
      // The reopened device counts time from 0 again: carry on from where the last frame
      // was, plus the time the device was away.
      ts_offset_ = last_timestamp_ >= 0 ? last_timestamp_ + outage_seconds_ - f.timestamp : 0.0;
      rebase_ = false;
    }
    double t = f.timestamp + ts_offset_;
    if (last_timestamp_ >= 0 && !(t > last_timestamp_)) t = last_timestamp_ + 1e-6;  // stays increasing
    f.index = index_++;
    f.timestamp = t;
    last_timestamp_ = t;
    out = std::move(f);
    return true;
  }
}

bool ResilientSource::wait(double seconds) {
  // In slices, so a cancelled run does not wait out a 10 s back-off.
  while (seconds > 0) {
    if (interrupted()) return false;
    const double step = std::min(seconds, 0.05);
    clock_.sleep(step);
    seconds -= step;
  }
  return !interrupted();
}

bool ResilientSource::reconnect() {
  while (cfg_.max_attempts < 0 || outage_attempts_ < cfg_.max_attempts) {
    if (!wait(next_delay_)) return false;
    ++outage_attempts_;
    next_delay_ = std::min(next_delay_ * cfg_.backoff_factor, cfg_.max_backoff_seconds);
    try {
      std::shared_ptr<Source> s = open_();
      s->set_interrupt(interrupted_);
      replace(std::move(s));
      return true;  // back once it delivers a frame (read() says so)
    } catch (const SourceError& e) {
      last_reason_ = e.what();
      // Not a warning each: a camera away for a day would make thousands. The outage is one
      // camera_lost, one camera_back.
      spdlog::debug("{}: reopen attempt {} failed: {}", name_, outage_attempts_, last_reason_);
    }
  }
  throw SourceError(fmt::format("{}: lost ({}) and not back after {} reopen attempts over {:.1f} s; last: {}", name_,
                                outage_why_, outage_attempts_, clock_.now() - outage_start_, last_reason_));
}

bool ResilientSource::fit_size(Frame& f) {
  const cv::Size size = f.size();
  if (first_size_.empty()) {
    first_size_ = size;
    return true;
  }
  if (size == first_size_) {
    size_off_ = false;  // a later change is news again
    return true;
  }
  using P = ResilienceConfig::OnSizeChange;
  const std::string what = fmt::format("{}: frames are {}x{} now, {}x{} at the start", name_, size.width, size.height,
                                       first_size_.width, first_size_.height);
  if (cfg_.on_size_change == P::Fail) throw SourceError(what + " (on_resize=fail)");
  if (!size_off_)  // once per change, not once per frame
    warnings_.add("frame_size_changed",
                  what + (cfg_.on_size_change == P::Resize ? "; resized to the start's size" : "; dropped"), index_);
  size_off_ = true;
  if (cfg_.on_size_change == P::Drop) return false;
  auto fit = [&](cv::Mat& m, int interp) {
    if (!m.empty() && m.size() != first_size_) cv::resize(m, m, first_size_, 0, 0, interp);
  };
  fit(f.color, cv::INTER_AREA);
  fit(f.right, cv::INTER_AREA);
  fit(f.depth, cv::INTER_NEAREST);  // depth in mm: never blend a near and a far reading
  return true;
}

SourceInfo ResilientSource::info() const {
  SourceInfo i = info_;
  i.details += (i.details.empty() ? "" : "; ") + std::string("reopened with back-off when lost");
  return i;
}

std::vector<SourceControl> ResilientSource::controls() const {
  const auto s = current();
  return s ? s->controls() : std::vector<SourceControl>{};
}

double ResilientSource::set_control(const std::string& name, double value) {
  const auto s = current();
  if (!s) throw SourceError(name_ + ": the device is away (reconnecting); " + name + " not set");
  return s->set_control(name, value);
}

std::vector<SourceWarning> ResilientSource::take_warnings() { return warnings_.take(); }

void ResilientSource::set_interrupt(std::function<bool()> interrupted) {
  interrupted_ = std::move(interrupted);
  if (inner_) inner_->set_interrupt(interrupted_);
}

}  // namespace handsight
