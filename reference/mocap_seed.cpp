#include "mocap_seed.hpp"

#include <algorithm>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace handsight::reference {

SeedMocap::SeedMocap(const std::string& cascade, cv::Scalar lo, cv::Scalar hi, int median)
    : lo_(lo), hi_(hi), median_(median) {
  if (!cascade_.load(cascade)) throw std::runtime_error("seed mocap: cannot load " + cascade);
}

void SeedMocap::process(const cv::Mat& left, const cv::Mat& right, SeedMocapResult& out) {
  for (int v = 0; v < 2; ++v) {
    cv::Mat hsv, mask, a, b;
    cv::cvtColor(v == 0 ? left : right, hsv, cv::COLOR_BGR2HSV);
    if (lo_[0] <= hi_[0]) {
      cv::inRange(hsv, lo_, hi_, mask);
    } else {
      cv::inRange(hsv, lo_, cv::Scalar(180, hi_[1], hi_[2]), a);
      cv::inRange(hsv, cv::Scalar(0, lo_[1], lo_[2]), hi_, b);
      mask = a | b;
    }
    cv::medianBlur(mask, mask, median_);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    std::sort(contours.begin(), contours.end(),
              [](const auto& x, const auto& y) { return cv::contourArea(x) > cv::contourArea(y); });
    out.centres[v].clear();
    for (size_t i = 0; i < std::min<size_t>(3, contours.size()); ++i)
      out.centres[v].push_back(cv::minAreaRect(contours[i]).center);
  }
  cv::Mat gray;
  cv::cvtColor(left, gray, cv::COLOR_BGR2GRAY);
  cv::equalizeHist(gray, gray);
  std::vector<cv::Rect> faces;
  cascade_.detectMultiScale(gray, faces, 1.1, 3, 0, cv::Size(24, 24));
  const auto& c = out.centres[0];
  out.head = -1;
  out.hands = {-1, -1};
  cv::Point2d target = last_head_;
  if (!faces.empty()) target = (faces[0].tl() + faces[0].br()) * 0.5;
  if (target.x >= 0 && !c.empty()) {
    int best = 0;
    for (size_t i = 1; i < c.size(); ++i)
      if (cv::norm(c[i] - target) < cv::norm(c[static_cast<size_t>(best)] - target)) best = static_cast<int>(i);
    out.head = best;
    last_head_ = c[static_cast<size_t>(best)];
  }
  std::vector<int> rest;
  for (int i = 0; i < static_cast<int>(c.size()); ++i)
    if (i != out.head) rest.push_back(i);
  std::sort(rest.begin(), rest.end(),
            [&](int x, int y) { return c[static_cast<size_t>(x)].x < c[static_cast<size_t>(y)].x; });
  for (size_t k = 0; k < std::min<size_t>(2, rest.size()); ++k) out.hands[k] = rest[k];
}

}  // namespace handsight::reference
