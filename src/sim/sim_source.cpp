// Placeholder synthetic camera until the simulator lands: a moving test pattern, so every
// pipeline can run without hardware. The simulator issue replaces this file.
#include "handsight/sim/sim_source.hpp"

#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"

namespace handsight {
namespace {
class TestPatternSource final : public Source {
 public:
  explicit TestPatternSource(const SourceSpec& s) : spec_(s) {
    frames_ = static_cast<int64_t>(s.option_number("frames", 300));
    size_ = {static_cast<int>(s.option_number("width", 640)), static_cast<int>(s.option_number("height", 480))};
    if (size_.width <= 0 || size_.height <= 0) throw InputError("sim: width and height must be positive");
  }
  bool read(Frame& out) override {
    if (frames_ >= 0 && index_ >= frames_) return false;
    out = Frame{};
    out.kind = FrameKind::Color;
    out.index = index_;
    out.timestamp = index_ / 30.0;
    out.color.create(size_, CV_8UC3);
    for (int y = 0; y < size_.height; ++y) {
      auto* row = out.color.ptr<cv::Vec3b>(y);
      for (int x = 0; x < size_.width; ++x)
        row[x] = cv::Vec3b(static_cast<uchar>(x + index_), static_cast<uchar>(y), static_cast<uchar>(128));
    }
    const cv::Point c(static_cast<int>(size_.width / 2 + size_.width / 3 * std::sin(index_ * 0.05)), size_.height / 2);
    cv::circle(out.color, c, 30, cv::Scalar(255, 255, 255), cv::FILLED);
    out.truth = {{"scene", "testpattern"}, {"circle", {c.x, c.y}}};
    ++index_;
    return true;
  }
  SourceInfo info() const override {
    return {"sim:" + spec_.arg, "sim", size_, 30.0, false, frames_, "test pattern"};
  }

 private:
  SourceSpec spec_;
  int64_t frames_, index_ = 0;
  cv::Size size_;
};
}  // namespace

std::unique_ptr<Source> open_sim_source(const SourceSpec& spec) {
  return std::make_unique<TestPatternSource>(spec);
}

}  // namespace handsight
