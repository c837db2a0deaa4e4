// The followed face by template matching between detections (see face_track.hpp).
#include "face_track.hpp"

#include <algorithm>

#include <opencv2/imgproc.hpp>

namespace handsight::mocap {

void FaceTemplate::start(const cv::Mat& bgr, const cv::Rect& face) {
  const cv::Rect f = face & cv::Rect(0, 0, bgr.cols, bgr.rows);
  if (f.width < 8 || f.height < 8) {
    templ_.release();
    return;
  }
  scale_ = std::min(1.0, static_cast<double>(width_) / f.width);
  cv::cvtColor(bgr(f), gray_, cv::COLOR_BGR2GRAY);
  cv::resize(gray_, templ_, cv::Size(std::max(4, cvRound(f.width * scale_)), std::max(4, cvRound(f.height * scale_))),
             0, 0, cv::INTER_AREA);
  box_ = face;
}

bool FaceTemplate::track(const cv::Mat& bgr, cv::Rect& face) {
  score_ = 0;
  if (templ_.empty()) return false;
  const int gx = std::max(2, cvRound(box_.width * search_)), gy = std::max(2, cvRound(box_.height * search_));
  const cv::Rect win =
      cv::Rect(box_.x - gx, box_.y - gy, box_.width + 2 * gx, box_.height + 2 * gy) & cv::Rect(0, 0, bgr.cols, bgr.rows);
  const cv::Size s(cvRound(win.width * scale_), cvRound(win.height * scale_));
  if (s.width <= templ_.cols || s.height <= templ_.rows) return false;
  cv::cvtColor(bgr(win), gray_, cv::COLOR_BGR2GRAY);
  cv::resize(gray_, small_, s, 0, 0, cv::INTER_AREA);
  cv::matchTemplate(small_, templ_, result_, cv::TM_CCOEFF_NORMED);
  double best = 0;
  cv::Point at;
  cv::minMaxLoc(result_, nullptr, &best, nullptr, &at);
  score_ = best;
  if (best < min_score_) return false;
  face = cv::Rect(win.x + cvRound(at.x / scale_), win.y + cvRound(at.y / scale_), box_.width, box_.height);
  return true;
}

}  // namespace handsight::mocap
