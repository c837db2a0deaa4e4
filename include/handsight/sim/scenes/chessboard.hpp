#pragma once
// sim:chessboard — a planar calibration chessboard at random poses, rendered through a
// distorting camera (or a stereo rig) by per-pixel inverse mapping with supersampling.
// Options: board=9x6 (inner corners), square=25 (mm), stereo=0|1, hold=1 (frames each pose
// is held, for "steady board" capture), noise=2 (sensor noise sigma at mid grey, through the
// imaging chain), samples=3 (per axis).
// Truth per frame: board pose (board -> left camera, rvec/tvec in mm) and the exact
// projections of every inner corner in each image.
#include "handsight/geometry/camera_model.hpp"

namespace handsight::sim {

/// The rig the chessboard scene renders through for an image size (the left camera is the
/// mono camera). Exposed so tests can compare calibrations with the truth directly.
StereoRig chessboard_scene_rig(cv::Size size, double baseline_mm = 60.0);

}  // namespace handsight::sim
