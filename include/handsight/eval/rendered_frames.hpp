#pragma once
// Shared by `handsight bench` harnesses and the Google Benchmark binaries: frames rendered once,
// before any timing, and OpenCV's own threads off while timing ("one thread").
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

#include "handsight/core/error.hpp"
#include "handsight/core/progress.hpp"
#include "handsight/core/source.hpp"
#include "handsight/io/sources.hpp"

namespace handsight {

/// Up to `max_frames` colour frames of `source` (all of them when max_frames <= 0), cloned.
/// Throws InputError when the source gives none or a frame without a colour image.
inline std::vector<cv::Mat> render_color_frames(const std::string& source, int max_frames = 0, bool progress = false) {
  std::vector<cv::Mat> frames;
  auto src = open_source(source);
  Progress p("render", max_frames > 0 ? max_frames : 0, progress);
  Frame f;
  while ((max_frames <= 0 || static_cast<int>(frames.size()) < max_frames) && src->read(f)) {
    if (f.color.empty()) throw InputError("bench: '" + source + "' gives no colour frames");
    frames.push_back(f.color.clone());
    p.tick();
  }
  p.finish();
  if (frames.empty()) throw InputError("bench: '" + source + "' gave no frames");
  return frames;
}

/// OpenCV's parallel_for (cvtColor, inRange, resize, ...) runs on one thread for the scope.
struct OpenCvOneThread {
  int before = cv::getNumThreads();
  OpenCvOneThread() { cv::setNumThreads(1); }
  ~OpenCvOneThread() { cv::setNumThreads(before); }
  OpenCvOneThread(const OpenCvOneThread&) = delete;
  OpenCvOneThread& operator=(const OpenCvOneThread&) = delete;
};

}  // namespace handsight
