// stereo:LEFT,RIGHT — two sources grabbed together, paired by time (issue 17: drift).
#include "handsight/io/stereo_source.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include <fmt/format.h>

#include "handsight/core/error.hpp"
#include "handsight/core/log.hpp"
#include "handsight/io/file_sources.hpp"
#include "handsight/io/sources.hpp"

namespace handsight {
namespace {

class StereoSource final : public Source {
 public:
  StereoSource(std::string name, std::unique_ptr<Source> left, std::unique_ptr<Source> right, StereoConfig cfg)
      : name_(std::move(name)), left_(std::move(left)), right_(std::move(right)), cfg_(cfg) {
    const double fps = left_->info().fps;
    tolerance_ = cfg_.tolerance_seconds != 0 ? cfg_.tolerance_seconds : 0.5 / (fps > 0 ? fps : 30.0);
  }
  bool read(Frame& out) override {
    Frame l, r;
    const bool hl = read_side(*left_, "left", l);
    const bool hr = read_side(*right_, "right", r);
    if (!hl || !hr) {
      if (hl != hr) spdlog::warn("stereo: {} view ended first at frame {}", hl ? "right" : "left", index_);
      return false;
    }
    if (tolerance_ >= 0 && !resync(l, r)) return false;
    if (l.color.empty() || r.color.empty()) throw SourceError("stereo: both views must be colour sources");
    if (l.color.size() != r.color.size())
      throw SourceError("stereo: left and right views differ in size (" + std::to_string(l.color.cols) + "x" +
                        std::to_string(l.color.rows) + " vs " + std::to_string(r.color.cols) + "x" +
                        std::to_string(r.color.rows) + ")");
    out = Frame{};
    out.kind = FrameKind::Stereo;
    out.index = index_++;
    out.timestamp = l.timestamp;
    out.color = l.color;
    out.right = r.color;
    if (!l.truth.is_null()) out.truth = l.truth;
    return true;
  }
  SourceInfo info() const override {
    SourceInfo a = left_->info(), b = right_->info();
    int64_t n = (a.frame_count >= 0 && b.frame_count >= 0) ? std::min(a.frame_count, b.frame_count) : -1;
    return {name_, "stereo", a.size, a.fps, a.live || b.live, n, "left: " + a.details + "; right: " + b.details, {}};
  }
  /// A control both views have keeps its name and sets both (the value shown is the left's);
  /// one only a view has is "left.NAME" or "right.NAME".
  std::vector<SourceControl> controls() const override {
    const auto l = left_->controls(), r = right_->controls();
    auto has = [](const std::vector<SourceControl>& v, const std::string& n) {
      return std::any_of(v.begin(), v.end(), [&](const SourceControl& c) { return c.name == n; });
    };
    std::vector<SourceControl> out;
    for (const auto& c : l) {
      if (has(r, c.name)) {
        out.push_back(c);
        continue;
      }
      SourceControl s = c;
      s.name = "left." + c.name;
      s.label = "Left " + c.label;
      out.push_back(s);
    }
    for (const auto& c : r) {
      if (has(l, c.name)) continue;
      SourceControl s = c;
      s.name = "right." + c.name;
      s.label = "Right " + c.label;
      out.push_back(s);
    }
    return out;
  }
  double set_control(const std::string& name, double value) override {
    check_control(controls(), name, value, name_);
    if (name.rfind("left.", 0) == 0) return left_->set_control(name.substr(5), value);
    if (name.rfind("right.", 0) == 0) return right_->set_control(name.substr(6), value);
    // Both views share the range only when they are alike: each checks the value itself.
    const double held = left_->set_control(name, value);
    right_->set_control(name, value);
    return held;
  }
  std::vector<SourceWarning> take_warnings() override { return warnings_.take(); }
  void set_interrupt(std::function<bool()> interrupted) override {
    left_->set_interrupt(interrupted);
    right_->set_interrupt(std::move(interrupted));
  }

 private:
  /// One view's next frame; its warnings join the pair's, saying which view.
  bool read_side(Source& s, const char* side, Frame& f) {
    bool got = false;
    try {
      got = s.read(f);
    } catch (...) {
      collect(s, side);
      throw;
    }
    collect(s, side);
    return got;
  }
  void collect(Source& s, const char* side) {
    for (auto& w : s.take_warnings()) {
      w.message = std::string(side) + " view: " + w.message;
      warnings_.add(std::move(w));
    }
  }
  /// Drops the older view's frames until the pair is within tolerance of the first pair's
  /// offset (the views' clocks start apart; what matters is that they stay so). False when
  /// a view ends meanwhile.
  bool resync(Frame& l, Frame& r) {
    if (!have_base_) {
      base_ = l.timestamp - r.timestamp;
      have_base_ = true;
      return true;
    }
    const double drift = l.timestamp - r.timestamp - base_;
    if (std::abs(drift) <= tolerance_) return true;
    int dropped_l = 0, dropped_r = 0;
    double d = drift;
    bool rebased = false;
    while (std::abs(d) > tolerance_) {
      if (dropped_l + dropped_r >= cfg_.max_skip) {
        base_ = l.timestamp - r.timestamp;  // a step, not a slip: carry on at the new offset
        rebased = true;
        break;
      }
      if (d > 0) {  // the left view is ahead: the right frame is the older one
        if (!read_side(*right_, "right", r)) return false;
        ++dropped_r;
      } else {
        if (!read_side(*left_, "left", l)) return false;
        ++dropped_l;
      }
      d = l.timestamp - r.timestamp - base_;
    }
    ++resyncs_;
    warnings_.add("stereo_drift",
                  fmt::format("{}: the views drifted {:.1f} ms apart (the {} view ahead; tolerance {:.1f} ms); "
                              "dropped {} left and {} right frame{} to pair them again{}",
                              name_, std::abs(drift) * 1000, drift > 0 ? "left" : "right", tolerance_ * 1000,
                              dropped_l, dropped_r, dropped_l + dropped_r == 1 ? "" : "s",
                              rebased ? fmt::format("; no match within {} frames, so their offset now is the new "
                                                    "normal",
                                                    cfg_.max_skip)
                                      : ""),
                  index_);
    return true;
  }

  std::string name_;
  std::unique_ptr<Source> left_, right_;
  StereoConfig cfg_;
  double tolerance_ = 0;
  bool have_base_ = false;
  double base_ = 0;  ///< left − right timestamp of the first pair
  int64_t index_ = 0;
  int64_t resyncs_ = 0;
  SourceWarningBuffer warnings_;
};

/// The comma that starts the right source: one followed by "scheme:".
size_t find_split(const std::string& s) {
  for (size_t i = s.find(','); i != std::string::npos; i = s.find(',', i + 1)) {
    size_t j = i + 1;
    while (j < s.size() && std::isalpha(static_cast<unsigned char>(s[j]))) ++j;
    if (j > i + 1 && j < s.size() && s[j] == ':') return i;
  }
  return std::string::npos;
}

}  // namespace

std::unique_ptr<Source> make_stereo_source(std::string name, std::unique_ptr<Source> left,
                                           std::unique_ptr<Source> right, StereoConfig config) {
  return std::make_unique<StereoSource>(std::move(name), std::move(left), std::move(right), config);
}

std::unique_ptr<Source> open_stereo_source(const SourceSpec& spec) {
  const auto split = find_split(spec.arg);
  if (split == std::string::npos)
    throw InputError("stereo '" + spec.arg + "': expected stereo:LEFT,RIGHT (two source strings)");
  auto left = open_source(spec.arg.substr(0, split));
  auto right = open_source(spec.arg.substr(split + 1));
  return make_stereo_source("stereo:" + spec.arg, std::move(left), std::move(right));
}

}  // namespace handsight
