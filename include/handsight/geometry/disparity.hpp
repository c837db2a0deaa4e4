#pragma once
// Dense disparity on rectified pairs: OpenCV block matching (BM) and semi-global matching
// (SGBM) with every parameter adjustable and saved, sub-pixel (1/16 px) output, the
// left-right consistency check, the speckle filter, and reprojection to 3-D with Q.
#include <map>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

namespace handsight::geometry {

struct DisparityParams {
  std::string algorithm = "sgbm";  ///< "sgbm" | "bm"
  int min_disparity = 0;
  int num_disparities = 128;  ///< search range, a positive multiple of 16
  int block_size = 5;         ///< odd; BM needs 5..255
  int p1 = -1;                ///< SGBM smoothness penalties; -1 = 8 * channels * block²
  int p2 = -1;                ///< -1 = 32 * channels * block²
  int lr_max_diff = 1;        ///< left-right check tolerance (px); < 0 disables it
  int pre_filter_cap = 63;
  int uniqueness = 5;              ///< % margin of the best cost over the second best
  int speckle_window = 200;        ///< speckle filter: max blob size (px) removed; 0 disables
  int speckle_range = 2;           ///< max disparity step (px) inside one blob
  std::string sgbm_mode = "3way";  ///< "sgbm" (5 paths) | "hh" (8 paths) | "3way" | "hh4"
  int bm_pre_filter_size = 9;
  int bm_texture_threshold = 10;
  /// Pads both images on the left by the search range so the leftmost columns get a
  /// disparity too (without it OpenCV leaves min+num columns empty).
  bool pad_left = true;

  /// Sets one parameter by name (the keys write() uses); throws InputError for an unknown
  /// key or a bad value.
  void set(const std::string& key, const std::string& value);
  void set_all(const std::map<std::string, std::string>& kv);
  /// Throws InputError when inconsistent (range not a multiple of 16, even block, ...).
  void validate() const;
  void write(cv::FileStorage& fs) const;  ///< under a "disparity" map
  static DisparityParams read(const cv::FileNode& root, const std::string& what);
};

/// A configured matcher; reuses its buffers between calls.
class DisparityMatcher {
 public:
  explicit DisparityMatcher(const DisparityParams& params);
  /// Rectified left/right (BGR or grey, same size) -> disparity in pixels (CV_32FC1,
  /// sub-pixel); pixels without a valid match are -1.
  void compute(const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity);
  const DisparityParams& params() const { return params_; }

 private:
  DisparityParams params_;
  cv::Ptr<cv::StereoMatcher> matcher_;
  cv::Mat left_in_, right_in_, left_pad_, right_pad_, raw_padded_, raw_;  // reused between calls
};

/// Disparity (px, invalid < min) -> 3-D points in the rectified left camera frame
/// (CV_32FC3, mm when Q came from a rig in mm); invalid pixels become NaN.
void reproject_to_3d(const cv::Mat& disparity, const cv::Matx44d& Q, cv::Mat& xyz);

/// Scores a disparity map against ground truth (CV_32F px, truth <= 0 = unknown):
/// bad-N = share of pixels with known truth *and* an estimate that are off by more than
/// N px; density = share of known-truth pixels that got an estimate.
struct DisparityScore {
  double bad1 = 0, bad2 = 0, density = 0;
};
DisparityScore score_disparity(const cv::Mat& disparity, const cv::Mat& truth);

/// Colour picture of a disparity map (invalid = black), for reports.
cv::Mat colorize_disparity(const cv::Mat& disparity, double max_disparity);

}  // namespace handsight::geometry
