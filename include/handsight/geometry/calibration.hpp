#pragma once
// Camera and stereo calibration from chessboard views, rectification and the OpenCV
// FileStorage YAML they are stored in (seed 003 §3.2: the rig is calibrated once, from
// several views of a checkerboard, by minimising the reprojection error of its corners).
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "handsight/geometry/camera_model.hpp"
#include "handsight/geometry/chessboard.hpp"
#include "handsight/geometry/disparity.hpp"

namespace handsight::geometry {

/// One image's detected board, with the name it is reported under.
struct BoardView {
  std::string name;
  BoardDetection detection;
};

struct ViewReport {
  std::string name;
  bool used = false;
  std::string reason;  ///< why it was rejected (empty when used)
  double rms_px = 0;   ///< this view's reprojection RMS (px) in the final calibration
  double edge_width_px = 0;
};

struct CalibrationOptions {
  int flags = 0;  ///< extra cv::calibrateCamera flags (k1 k2 p1 p2 k3 are estimated by default)
  /// A view whose RMS exceeds max(outlier_factor * median, outlier_min_px) is dropped and
  /// the calibration rerun (once per round).
  double outlier_factor = 3.0;
  double outlier_min_px = 1.0;
  int outlier_rounds = 2;
  int min_views = 3;
};

struct CameraCalibration {
  CameraModel camera;
  double rms_px = 0;  ///< over every corner of the used views
  std::vector<ViewReport> views;
  std::vector<std::string> used_names() const;
};

/// Calibrates one camera from board views (views not found are reported, not used).
/// Throws InputError when fewer than options.min_views views are usable.
CameraCalibration calibrate_camera(const std::vector<BoardView>& views, cv::Size image_size, const BoardSpec& board,
                                   const CalibrationOptions& options = {});

struct Rectification {
  cv::Matx33d R1, R2;                  ///< rotation of each camera into the common rectified frame
  cv::Matx34d P1, P2;                  ///< rectified projections (P2 holds -f * baseline in (0,3))
  cv::Matx44d Q;                       ///< disparity-to-depth (cv::reprojectImageTo3D)
  cv::Rect roi1, roi2;                 ///< valid pixels
  cv::Mat map1x, map1y, map2x, map2y;  ///< cv::remap look-up tables (CV_32FC1)
  cv::Size size;
};

/// cv::stereoRectify (CALIB_ZERO_DISPARITY) + cv::initUndistortRectifyMap for both cameras.
/// alpha: 0 = only valid pixels, 1 = every source pixel, -1 = OpenCV's default.
Rectification rectify(const StereoRig& rig, double alpha = 0);
/// Remaps a pair through the rectification's look-up tables (output buffers are reused).
void rectify_pair(const Rectification& rect, const cv::Mat& left, const cv::Mat& right, cv::Mat& left_out,
                  cv::Mat& right_out);

struct StereoPairReport {
  std::string name;
  bool used = false;
  std::string reason;
  double rms_px = 0;       ///< both images' reprojection RMS in the stereo calibration
  double epipolar_px = 0;  ///< mean |a x + b y + c| of its corners
};

struct StereoCalibrationOptions {
  CalibrationOptions mono;  ///< per-camera calibration (first step)
  /// Pairs whose RMS exceeds max(outlier_factor * median, outlier_min_px) are dropped and
  /// the stereo calibration rerun.
  double outlier_factor = 3.0;
  double outlier_min_px = 1.0;
  int min_pairs = 3;
};

struct StereoCalibration {
  StereoRig rig;
  cv::Matx33d E, F;
  double rms_px = 0;                         ///< cv::stereoCalibrate's RMS over both images of used pairs
  double epipolar_px = 0;                    ///< OpenCV stereo_calib sample's average epipolar error
  double left_rms_px = 0, right_rms_px = 0;  ///< per-camera calibration RMS
  std::string recipe;                        ///< which stereo recipe won (see calibrate_stereo)
  std::vector<StereoPairReport> pairs;
  Rectification rect;
  DisparityParams disparity;  ///< the rig's matcher settings, saved with it ("disparity" map)
};

/// The figures of a stereo calibration as JSON (stereo_rms_px, epipolar_error_px,
/// pairs_used, pairs_total, left_rms_px, right_rms_px, baseline_mm, recipe, pairs[]): the
/// one shape `calibrate stereo --json` and `bench stereo_calib` both write.
nlohmann::json stereo_report_json(const StereoCalibration& c);

/// Recipe: each camera is calibrated alone (outlier views dropped, rerun), then the pair
/// with those intrinsics fixed (CALIB_FIX_INTRINSIC) and, separately, refined jointly from
/// them (CALIB_USE_INTRINSIC_GUESS); the one with the lower epipolar error is kept. Pairs
/// with an outlying RMS are dropped and the stereo step rerun. Left and right corner orders
/// are made consistent (OpenCV may report a 180°-rotated grid in one image).
/// `left`/`right` must have the same length (pairs by index); throws InputError otherwise,
/// or when fewer than min_pairs pairs are usable.
StereoCalibration calibrate_stereo(const std::vector<BoardView>& left, const std::vector<BoardView>& right,
                                   cv::Size image_size, const BoardSpec& board,
                                   const StereoCalibrationOptions& options = {});

/// OpenCV stereo_calib sample's check: undistort each image's points (P = K), compute the
/// epilines of the other image's points with F and average |a x + b y + c| over all points
/// of both images.
double epipolar_error(const StereoRig& rig, const cv::Matx33d& F, const std::vector<cv::Point2f>& left,
                      const std::vector<cv::Point2f>& right);

/// Writes the calibration as OpenCV FileStorage (YAML when the path ends .yaml/.yml, XML for
/// .xml): M1 D1 M2 D2 R T E F R1 R2 P1 P2 Q image_width image_height (the stereo_calib and
/// stereo_match samples' keys), plus rms, epipolar error, the per-pair report and the
/// disparity parameters. Atomic.
void write_stereo_calibration(const std::string& path, const StereoCalibration& c);
/// Reads a file written by write_stereo_calibration (or any file with M1 D1 M2 D2 R T);
/// recomputes E, F and the rectification. Throws InputError naming the file and the reason.
StereoCalibration read_stereo_calibration(const std::string& path);

/// Camera YAML (camera_matrix, distortion_coefficients, image_width/height, as OpenCV's
/// calibration sample writes) plus avg_reprojection_error and per-view errors. Atomic.
void write_camera_calibration(const std::string& path, const CameraCalibration& c);
CameraModel read_camera_calibration(const std::string& path);

/// Fundamental and essential matrices of a rig (E = [T]x R, F = K2^-T E K1^-1).
cv::Matx33d essential_matrix(const StereoRig& rig);
cv::Matx33d fundamental_matrix(const StereoRig& rig);

}  // namespace handsight::geometry
