#pragma once
// Fault-injecting test sources (issue 17): a pattern generator, a wrapper that misbehaves on
// a script, and a fake camera that can be unplugged and come back, all on a fake clock so
// back-off, stalls and drift are tested without waiting.
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"
#include "handsight/core/source.hpp"
#include "handsight/io/resilient_source.hpp"

namespace handsight::testing {

/// Time that passes only when told: `now` is read by the wrapper, sources advance it as if
/// frames took real time, and sleeps are recorded.
struct FakeClock {
  double t = 0;
  std::vector<double> sleeps;
  ResilienceClock clock() {
    return {[this] { return t; },
            [this](double s) {
              sleeps.push_back(s);
              t += s;
            }};
  }
};

/// Frame number `n`'s picture: a flat colour that encodes n (red = n % 256, green = n / 256).
inline cv::Mat numbered_picture(int64_t n, cv::Size size = {32, 24}) {
  return cv::Mat(size, CV_8UC3, cv::Scalar(7, static_cast<double>(n / 256 % 256), static_cast<double>(n % 256)));
}
/// The number numbered_picture() encoded (-1 when the picture was not one of them).
inline int64_t picture_number(const cv::Mat& m) {
  if (m.empty() || m.type() != CV_8UC3) return -1;
  const cv::Vec3b p = m.at<cv::Vec3b>(m.rows / 2, m.cols / 2);
  return p[1] * 256 + p[2];
}

/// `n` frames (-1: endless) at `fps`, frame i showing numbered_picture(i); each read
/// advances `clock` (when given) by one frame period, as a camera would take.
class PatternSource : public Source {
 public:
  PatternSource(int64_t n, bool live, double fps = 30, FakeClock* clock = nullptr)
      : n_(n), live_(live), fps_(fps), clock_(clock) {}
  bool read(Frame& f) override {
    if (n_ >= 0 && i_ >= n_) return false;
    if (clock_) clock_->t += 1.0 / fps_;
    f = Frame{};
    f.index = i_;
    f.timestamp = static_cast<double>(i_) / fps_;
    f.color = numbered_picture(i_);
    ++i_;
    return true;
  }
  SourceInfo info() const override { return {"pattern", "test", {32, 24}, fps_, live_, n_, "pattern", {}}; }

 private:
  int64_t n_, i_ = 0;
  bool live_;
  double fps_;
  FakeClock* clock_;
};

/// What FaultSource does wrong, by read() call number (from 0).
struct FaultScript {
  std::set<int64_t> throw_at;          ///< these reads throw SourceError (the device failed)
  std::map<int64_t, double> stall_at;  ///< these reads first let this many seconds pass (no frame)
  std::map<int64_t, int> skip_at;      ///< these reads first lose this many frames (the view slips)
  int64_t resize_from = -1, resize_to = -1;  ///< reads in [from, to) give frames of resize_size
  cv::Size resize_size{64, 48};
  int64_t end_at = -1;  ///< this read returns false (the stream stops)
};

/// Wraps a source and misbehaves on a script.
class FaultSource : public Source {
 public:
  FaultSource(std::unique_ptr<Source> inner, FaultScript script, FakeClock* clock = nullptr)
      : inner_(std::move(inner)), script_(std::move(script)), clock_(clock) {}
  bool read(Frame& f) override {
    const int64_t n = reads_++;
    if (n == script_.end_at) return false;
    if (script_.throw_at.count(n)) throw SourceError("fault source: camera 7 stopped delivering frames (read " + std::to_string(n) + ")");
    if (auto it = script_.stall_at.find(n); it != script_.stall_at.end() && clock_) clock_->t += it->second;
    if (auto it = script_.skip_at.find(n); it != script_.skip_at.end())
      for (int k = 0; k < it->second; ++k) {
        Frame lost;
        if (!inner_->read(lost)) return false;
      }
    if (!inner_->read(f)) return false;
    if (n >= script_.resize_from && n < script_.resize_to) {
      cv::Mat big;
      cv::resize(f.color, big, script_.resize_size, 0, 0, cv::INTER_NEAREST);
      f.color = big;
    }
    return true;
  }
  SourceInfo info() const override { return inner_->info(); }

 private:
  std::unique_ptr<Source> inner_;
  FaultScript script_;
  FakeClock* clock_;
  int64_t reads_ = 0;
};

/// A camera on a fake USB port: it delivers numbered frames (numbered across reopens, as the
/// scene goes on while it is away), is unplugged when it reaches a frame in `unplug_at`, and
/// refuses the next `absent_opens` open attempts before it is back. Its timestamps restart at
/// 0 with each open, as a real device's do.
struct FakeCamera {
  FakeClock* clock = nullptr;
  std::set<int64_t> unplug_at;
  int absent_opens = 0;      ///< open attempts that fail after an unplug (-1: it never returns)
  int dead_opens = 0;        ///< then reopens that succeed but fail at their first read
  std::map<int64_t, cv::Size> size_from;  ///< from frame k on, frames have this size
  std::map<int64_t, double> stall_before;  ///< frame k comes this many seconds late
  int64_t frames = -1;       ///< -1: endless
  double fps = 30;
  bool present = true;
  int64_t next = 0;          ///< the next frame number it will show
  std::vector<double> open_times;  ///< clock time of every open attempt
};

class FakeCameraSource : public Source {
 public:
  FakeCameraSource(std::shared_ptr<FakeCamera> cam, bool dead) : cam_(std::move(cam)), dead_(dead) {}
  bool read(Frame& f) override {
    FakeCamera& c = *cam_;
    if (dead_) throw SourceError("camera 7: VIDIOC_DQBUF: No such device");
    if (!c.present) throw SourceError("camera 7 stopped delivering frames (unplugged?)");
    if (c.frames >= 0 && c.next >= c.frames) return false;
    if (c.unplug_at.erase(c.next)) {
      c.present = false;
      throw SourceError("camera 7 stopped delivering frames (unplugged?)");
    }
    if (c.clock) c.clock->t += 1.0 / c.fps;
    if (auto it = c.stall_before.find(c.next); it != c.stall_before.end() && c.clock) c.clock->t += it->second;
    cv::Size size{32, 24};
    for (const auto& [from, s] : c.size_from)
      if (c.next >= from) size = s;
    f = Frame{};
    f.index = local_;
    f.timestamp = static_cast<double>(local_) / c.fps;
    f.color = numbered_picture(c.next, size);
    ++local_;
    ++c.next;
    return true;
  }
  SourceInfo info() const override { return {"camera:7", "camera", {32, 24}, cam_->fps, true, -1, "fake camera", {}}; }

 private:
  std::shared_ptr<FakeCamera> cam_;
  bool dead_;
  int64_t local_ = 0;
};

/// What open_source would do for the fake camera: fails while it is away.
inline ResilientSource::Opener fake_camera_opener(std::shared_ptr<FakeCamera> cam) {
  return [cam]() -> std::unique_ptr<Source> {
    cam->open_times.push_back(cam->clock ? cam->clock->t : 0.0);
    if (!cam->present) {
      if (cam->absent_opens != 0) {
        if (cam->absent_opens > 0) --cam->absent_opens;
        throw SourceError("camera 7: /dev/video7 does not exist (no camera attached?)");
      }
      cam->present = true;
    }
    const bool dead = cam->open_times.size() > 1 && cam->dead_opens > 0;  // never the first open
    if (dead) --cam->dead_opens;
    return std::make_unique<FakeCameraSource>(cam, dead);
  };
}

}  // namespace handsight::testing
