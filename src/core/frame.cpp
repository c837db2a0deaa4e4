#include "handsight/core/frame.hpp"

namespace handsight {

const char* to_string(FrameKind k) {
  switch (k) {
    case FrameKind::Color: return "color";
    case FrameKind::Stereo: return "stereo";
    case FrameKind::Depth: return "depth";
  }
  return "?";
}

bool Frame::empty() const { return color.empty() && depth.empty(); }

cv::Size Frame::size() const {
  if (kind == FrameKind::Depth && !depth.empty()) return depth.size();
  return color.size();
}

}  // namespace handsight
