#pragma once
// Annotated video output (MJPG in AVI), written to a temporary name and renamed on close().
#include <filesystem>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

namespace handsight {

class AnnotatedVideoWriter {
 public:
  /// Opens lazily on the first frame (its size fixes the video size; later frames of
  /// another size are resized). Throws SinkError when the file cannot be created.
  AnnotatedVideoWriter(std::filesystem::path path, double fps);
  ~AnnotatedVideoWriter();
  void write(const cv::Mat& bgr_or_gray);
  void close();  ///< completes the file
  void abort();  ///< deletes the temporary file
  int64_t frames() const { return frames_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int64_t frames_ = 0;
};

}  // namespace handsight
