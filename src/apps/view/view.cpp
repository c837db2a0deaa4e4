// The built-in `view` app: how a user checks a camera, and the smoke test for every source.
#include "handsight/apps/view/view.hpp"

#include <opencv2/imgproc.hpp>

namespace handsight {
namespace {

class ViewApp final : public App {
 public:
  void process(const Frame& f, AppOutput& out) override {
    // Measured rate over the last second of source timestamps.
    times_.push_back(f.timestamp);
    while (times_.size() > 2 && times_.back() - times_.front() > 1.0) times_.erase(times_.begin());
    const double span = times_.back() - times_.front();
    const double fps = span > 0 ? (times_.size() - 1) / span : 0.0;
    // Gaps in the source's own numbering are frames dropped before us.
    if (last_index_ >= 0 && f.index > last_index_ + 1) dropped_ += f.index - last_index_ - 1;
    last_index_ = f.index;
    ++frames_;

    Event e = Event::make(EventType::Frame, "view", f.index, f.timestamp);
    const cv::Size s = f.size();
    e.data = {{"kind", to_string(f.kind)}, {"width", s.width},
              {"height", s.height},        {"fps", fps},
              {"dropped", dropped_},       {"has_truth", !f.truth.is_null()}};
    out.events.push_back(std::move(e));

    cv::Mat shown;
    if (f.kind == FrameKind::Depth && f.color.empty()) {
      cv::Mat d8;
      f.depth.convertTo(d8, CV_8U, 255.0 / 4000.0);
      cv::applyColorMap(d8, shown, cv::COLORMAP_JET);
    } else if (f.kind == FrameKind::Stereo) {
      cv::hconcat(f.color, f.right, shown);
    } else {
      shown = f.color.clone();
    }
    char text[160];
    std::snprintf(text, sizeof text, "#%lld  %dx%d  t=%.3fs  %.1f fps  dropped %lld", static_cast<long long>(f.index),
                  s.width, s.height, f.timestamp, fps, static_cast<long long>(dropped_));
    cv::putText(shown, text, {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 0}, 3, cv::LINE_AA);
    cv::putText(shown, text, {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {255, 255, 255}, 1, cv::LINE_AA);
    out.annotated = shown;
  }
  nlohmann::json summary() const override { return {{"frames", frames_}, {"dropped_at_source", dropped_}}; }

 private:
  std::vector<double> times_;
  int64_t last_index_ = -1, dropped_ = 0, frames_ = 0;
};

}  // namespace

AppSpec view_app_spec() {
  AppSpec s;
  s.name = "view";
  s.summary = "report each frame of any source (size, timestamp, fps, dropped frames)";
  s.default_source = "sim:testpattern";
  s.demo_frames = 120;
  s.create = [](const AppContext&) -> std::unique_ptr<App> { return std::make_unique<ViewApp>(); };
  s.options = [] { return std::vector<OptionInfo>{}; };
  return s;
}

}  // namespace handsight
