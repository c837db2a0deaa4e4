#pragma once
// Small files the io tests make for themselves.
#include <filesystem>
#include <fstream>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

namespace handsight::testing {

namespace fs = std::filesystem;

/// A fresh empty folder under the temp dir.
inline fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("handsight_io_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// Frame i of the tests' pattern: a flat colour that encodes i, so decoders can be checked.
inline cv::Mat pattern(int i, cv::Size size = {64, 48}) {
  return cv::Mat(size, CV_8UC3, cv::Scalar(10 * i % 256, 100, 200 - 5 * i % 200));
}

inline void write_images(const fs::path& dir, int n, const std::string& prefix = "img_") {
  for (int i = 0; i < n; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "%s%03d.png", prefix.c_str(), i);
    cv::imwrite((dir / name).string(), pattern(i));
  }
}

inline fs::path write_video(const fs::path& dir, int n) {
  const fs::path p = dir / "clip.avi";
  cv::VideoWriter w(p.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25, {64, 48});
  for (int i = 0; i < n; ++i) w.write(pattern(i));
  return p;
}

inline void write_garbage(const fs::path& p) { std::ofstream(p) << "this is not an image or a video\n"; }

}  // namespace handsight::testing
