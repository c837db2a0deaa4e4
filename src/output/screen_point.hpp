#pragma once
// Where a touch or pointing event lands on the calibrated screen, as a fraction of that screen:
// the event's `screen` pixels divided by its `data.screen_size` [W, H]. Shared by the TUIO sink
// (which sends the fraction) and the pointer sink (which scales it to the display's pixels).
#include <optional>
#include <string>

#include <opencv2/core/types.hpp>

#include "handsight/core/event.hpp"

namespace handsight::output_detail {

/// (screen.x / W, screen.y / H) clamped to [0, 1], or nothing when the event has no finite
/// `screen` or no `data.screen_size` of two finite numbers > 0 (a malformed event: skipped).
std::optional<cv::Point2d> normalised_screen(const Event& e);

/// Logs the first malformed event a sink skips (later ones only count, so a broken app cannot
/// flood the log) and counts them all.
class SkipReport {
 public:
  explicit SkipReport(std::string sink) : sink_(std::move(sink)) {}
  void skipped(const Event& e, const char* why);
  long count() const { return count_; }

 private:
  std::string sink_;
  long count_ = 0;
};

}  // namespace handsight::output_detail
