#pragma once
// A Kinect-like structured-light depth sensor (seed 004 §3: 640x480, 11-bit, depth in mm):
// depth comes from a disparity measured in 1/8 pixel against an IR projector `baseline_mm`
// to the side, so the depth step grows with z^2 (step = z^2 / (8 f b)); surfaces the
// projector cannot see (the shadow beside every near edge) and some pixels at depth edges
// read 0; disparity noise; readings outside [min_mm, max_mm] read 0.
#include <cstdint>

#include <opencv2/core.hpp>

namespace handsight::sim {

struct DepthSensorModel {
  double focal_px = 580;          ///< IR camera focal length, pixels
  double baseline_mm = 75;        ///< IR projector to IR camera
  double subpixel = 8;            ///< disparity resolution: 1/subpixel pixel
  double disparity_noise = 0.05;  ///< Gaussian sigma, pixels
  double edge_dropout = 0.5;      ///< probability that a pixel at a depth edge reads 0
  double edge_jump_mm = 40;       ///< neighbour difference that makes an edge
  double min_mm = 400, max_mm = 4500;

  /// Depth step at z (mm): the change in z for one disparity step.
  double step_at(double z_mm) const { return z_mm * z_mm / (subpixel * focal_px * baseline_mm); }
  /// Quantised depth of an exact z (no noise): z -> disparity steps -> z, rounded to mm.
  double quantise(double z_mm) const;
};

/// Turns exact z (CV_32FC1 mm, 0 = nothing) into a sensor reading (CV_16UC1 mm, 0 = no
/// reading). The random draws come from a bank made once and read at a per-frame offset.
class DepthSensor {
 public:
  DepthSensor() = default;
  DepthSensor(const DepthSensorModel& m, cv::Size size, uint64_t seed);
  const DepthSensorModel& model() const { return m_; }
  void measure(const cv::Mat& z, cv::Mat& depth_mm, uint64_t frame_seed) const;

 private:
  static constexpr int kMargin = 64;
  DepthSensorModel m_;
  cv::Mat noise_;    ///< CV_32FC1 standard normal
  cv::Mat uniform_;  ///< CV_32FC1 uniform 0..1
};

}  // namespace handsight::sim
