#pragma once
// Timestamped frames: what every source yields and every app consumes.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

namespace handsight {

enum class FrameKind { Color, Stereo, Depth };

const char* to_string(FrameKind k);

/// One capture instant. Which images are set depends on `kind`:
///  - Color : `color` (CV_8UC3, BGR)
///  - Stereo: `color` is the left view, `right` the right view (both CV_8UC3, same size)
///  - Depth : `depth` (CV_16UC1, millimetres, 0 = no reading); `color` is the registered
///            colour image when the source has one, otherwise empty.
/// Mats are reference counted: copying a Frame shares pixels (a view, not a copy).
struct Frame {
  FrameKind kind = FrameKind::Color;
  int64_t index = 0;       ///< sequence number at the source, from 0, strictly increasing
  double timestamp = 0.0;  ///< seconds since the source started (capture time), increasing
  cv::Mat color;
  cv::Mat right;
  cv::Mat depth;
  /// Exact ground truth when the frame was rendered by the simulator; null otherwise.
  nlohmann::json truth;

  bool empty() const;
  /// Size of the primary image (colour/left, or depth).
  cv::Size size() const;
};

}  // namespace handsight
