#pragma once
// The followed face between two Haar detections: the last detected face's patch (grey, scaled
// so its width is `width_px`) matched by normalised cross-correlation in a window around it
// (cv::matchTemplate, TM_CCOEFF_NORMED). The box keeps the detected size; a frame is tracked
// only right after a detection (the next one detects again), so the template never drifts.
#include <opencv2/core.hpp>

namespace handsight::mocap {

class FaceTemplate {
 public:
  /// `width_px`: the template's width after scaling; `search`: the window grows this share of
  /// the face's width on each side; `min_score`: a weaker best match is no face.
  /// (Measured on Megamind.avi and sim:mocap seeds 1 and 3: 24 px / 0.3 / 0.7 lost 5 of 249
  /// Megamind frames and 32 / 0.3 / 0.85 6; 40 / 0.25 / 0.9 lost 1.)
  explicit FaceTemplate(int width_px = 40, double search = 0.25, double min_score = 0.9)
      : width_(width_px), search_(search), min_score_(min_score) {}
  /// A new template from a detected face in a BGR frame.
  void start(const cv::Mat& bgr, const cv::Rect& face);
  /// The face in this frame: true and `face` set when the match is good enough.
  bool track(const cv::Mat& bgr, cv::Rect& face);
  bool ready() const { return !templ_.empty(); }
  double last_score() const { return score_; }
  void reset() { templ_.release(); }

 private:
  int width_;
  double search_, min_score_, scale_ = 1, score_ = 0;
  cv::Rect box_;
  cv::Mat gray_, small_, templ_, result_;
};

}  // namespace handsight::mocap
