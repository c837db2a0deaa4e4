#pragma once
// Skin by a Bayes classifier on (hue, saturation) (seed 002 §2.1.2): one 2-D Gaussian per
// class (skin, not skin) fitted from labelled pixels, with class priors; a pixel is skin when
// P(skin) p(h,s | skin) > P(other) p(h,s | other). The decision is baked once into a 180 x 256
// table indexed by OpenCV's 8-bit HSV (H 0..179, S 0..255), so classifying a frame is one
// colour conversion and one look-up per pixel. Hue is circular: it is unwrapped around the
// skin mean (red sits at both ends of the range) before fitting and evaluating.
#include <string>

#include <opencv2/core.hpp>

namespace handsight {

struct Gaussian2 {
  cv::Vec2d mean{0, 0};
  cv::Matx22d cov = cv::Matx22d::eye();
  /// log N(x; mean, cov).
  double log_pdf(const cv::Vec2d& x) const;
};

struct SkinBayes {
  Gaussian2 skin, other;
  double prior_skin = 0.5;
  double hue_centre = 10;  ///< hue values are unwrapped to hue_centre +- 90 before use

  /// Hue (0..179) unwrapped around hue_centre.
  double unwrap(double h) const;
  /// The Bayes decision for one (H, S) value (OpenCV 8-bit HSV).
  bool is_skin(int h, int s) const;
  /// Fits both classes from CV_8UC3 BGR pixels `bgr` labelled by `mask` (non-zero = skin);
  /// `valid` (optional, non-zero = use) leaves pixels out. Accumulates: call add() per image
  /// then fit(). Throws InputError when a class has fewer than 10 pixels.
  void add(const cv::Mat& bgr, const cv::Mat& mask, const cv::Mat& valid = cv::Mat());
  /// `prior` in (0, 1) sets P(skin); 0 = the share of skin among the labelled pixels. Labelled
  /// frames are mostly background, so the measured share (~1 %) would call almost nothing skin:
  /// `board train-skin` uses 0.5 (the maximum-likelihood decision) unless told otherwise.
  void fit(double prior = 0);

  /// Accumulated counts per class (0 = other, 1 = skin): 180 x 256 CV_64F over (H, S).
  cv::Mat hs_hist[2];
};

/// The baked look-up table.
class SkinLut {
 public:
  SkinLut() = default;
  explicit SkinLut(const SkinBayes& model);
  /// CV_8UC3 BGR -> CV_8UC1 mask (255 = skin); `hsv` is scratch (reused between calls).
  void classify(const cv::Mat& bgr, cv::Mat& mask, cv::Mat& hsv) const;
  void classify(const cv::Mat& bgr, cv::Mat& mask) const {
    cv::Mat hsv;
    classify(bgr, mask, hsv);
  }
  bool at(int h, int s) const { return table_.at<uchar>(h, s) != 0; }
  const SkinBayes& model() const { return model_; }
  bool empty() const { return table_.empty(); }

  /// OpenCV YAML: kind "handsight.skin_bayes", the two Gaussians, prior and hue centre (the
  /// table is rebuilt on load). save() writes atomically.
  void save(const std::string& path, const std::string& made_by) const;
  /// Throws InputError naming the file and what is wrong (missing, not YAML, wrong kind,
  /// a key missing, a covariance that is not positive definite).
  static SkinLut load(const std::string& path);

 private:
  static SkinLut load_unchecked(const std::string& path);
  SkinBayes model_;
  cv::Mat table_;  ///< 180 x 256 CV_8U, 255 = skin
};

}  // namespace handsight
