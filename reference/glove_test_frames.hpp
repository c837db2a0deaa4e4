#pragma once
// Deterministic drawn glove frames for the segmentation tests and bench/glove_segment.cpp (they
// do not depend on the simulator): a textured low-saturation background, a white glove (palm +
// five fingers) carrying one patch per colour of sim::default_glove_palette(), optional
// glove-coloured clutter (smaller than the patches) and off-palette objects, optional sensor noise.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "handsight/segment/palette.hpp"

namespace handsight::reference {

struct GloveTestFrame {
  cv::Mat bgr;
  std::vector<cv::Point2d> patch_centroid;  ///< per palette colour: centroid of the drawn patch
  std::vector<int64_t> patch_area;          ///< per palette colour: pixels of the drawn patch
  std::vector<cv::Rect> clutter;            ///< boxes of the glove-coloured clutter objects
};

struct GloveTestFrameOptions {
  cv::Size size{640, 480};
  bool clutter = true;
  bool noise = false;             ///< Gaussian sensor noise, sigma 3 per channel
  bool antialias = true;          ///< anti-aliased patch edges (LINE_AA); false = hard edges
  cv::Point2d hand_offset{0, 0};  ///< moves the whole glove (clutter stays)
};

/// Palette made from the simulator's paint colours: hue of the paint, std 6 degrees,
/// S >= 0.35, V >= 0.2.
Palette glove_test_palette();

GloveTestFrame draw_glove_test_frame(uint64_t seed, const GloveTestFrameOptions& opt = {});

}  // namespace handsight::reference
