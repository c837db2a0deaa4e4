#include "screen_point.hpp"

#include <algorithm>
#include <cmath>

#include "handsight/core/log.hpp"

namespace handsight::output_detail {

std::optional<cv::Point2d> normalised_screen(const Event& e) {
  if (!e.screen || !std::isfinite(e.screen->x) || !std::isfinite(e.screen->y)) return std::nullopt;
  const auto it = e.data.find("screen_size");
  if (it == e.data.end() || !it->is_array() || it->size() != 2 || !(*it)[0].is_number() || !(*it)[1].is_number())
    return std::nullopt;
  const double w = (*it)[0].get<double>(), h = (*it)[1].get<double>();
  if (!std::isfinite(w) || !std::isfinite(h) || w <= 0 || h <= 0) return std::nullopt;
  return cv::Point2d(std::clamp(e.screen->x / w, 0.0, 1.0), std::clamp(e.screen->y / h, 0.0, 1.0));
}

void SkipReport::skipped(const Event& e, const char* why) {
  if (count_++ == 0)
    spdlog::warn("{}: skipping {} event of frame {} (id {}): {}; later skipped events are only counted", sink_,
                 to_string(e.type), e.frame, e.id, why);
}

}  // namespace handsight::output_detail
