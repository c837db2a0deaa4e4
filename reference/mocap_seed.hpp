#pragma once
// Seed 001 §4.6 written as printed, for `handsight bench mocap`: per view cvCvtColor to HSV,
// cvInRangeS, a CV_MEDIAN smoothing, cvFindContours (CV_RETR_EXTERNAL, CV_CHAIN_APPROX_SIMPLE),
// the three largest by cvContourArea, the centre of each cvMinAreaRect2; then the Haar
// classifier (haarcascade_frontalface_alt2) on the whole left frame, the region nearest the face
// labelled head (or the one nearest the last head), the others left/right by image side.
#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/objdetect.hpp>

namespace handsight::reference {

struct SeedMocapResult {
  std::array<std::vector<cv::Point2d>, 2> centres;  ///< per view, largest region first
  int head = -1;                                    ///< index into centres[0]
  std::array<int, 2> hands{-1, -1};                 ///< image-left, image-right regions
};

class SeedMocap {
 public:
  /// HSV range in OpenCV units (h_min > h_max wraps through red), as the app's seed mode uses.
  SeedMocap(const std::string& cascade, cv::Scalar lo, cv::Scalar hi, int median = 5);
  void process(const cv::Mat& left, const cv::Mat& right, SeedMocapResult& out);

 private:
  cv::CascadeClassifier cascade_;
  cv::Scalar lo_, hi_;
  int median_;
  cv::Point2d last_head_{-1, -1};
};

}  // namespace handsight::reference
