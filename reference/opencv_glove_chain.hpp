#pragma once
// The plain OpenCV way to find glove colour blobs, as a baseline for the benchmark and a second
// oracle for tests: cvtColor(BGR -> HSV_FULL, 8-bit), inRange per palette colour (two ranges
// when the hue interval crosses 0/360), connectedComponentsWithStats (4-connectivity, like the
// seed), largest component per colour. Buffers are reused between frames.
#include <vector>

#include <opencv2/core.hpp>

#include "handsight/blobs/color_blobs.hpp"
#include "handsight/segment/palette.hpp"

namespace handsight::reference {

class OpenCvGloveChain {
 public:
  explicit OpenCvGloveChain(const Palette& palette, int min_area = 50);
  /// Largest component per palette colour (area 0 = missing), same shape as ColorBlobExtractor.
  void process(const cv::Mat& bgr, std::vector<ColorBlob>& largest);
  std::vector<ColorBlob> process(const cv::Mat& bgr) {
    std::vector<ColorBlob> out;
    process(bgr, out);
    return out;
  }

  /// 8-bit HSV_FULL bounds of one colour: hue units are 360/256 degrees.
  struct Range {
    int h_lo, h_hi;  // inclusive, may wrap (h_lo > h_hi means [h_lo,255] U [0,h_hi])
    int s_lo, s_hi, v_lo, v_hi;
  };
  const std::vector<Range>& ranges() const { return ranges_; }

 private:
  std::vector<Range> ranges_;
  int min_area_;
  cv::Mat hsv_, mask_, mask2_, labels_, stats_, centroids_;
};

}  // namespace handsight::reference
