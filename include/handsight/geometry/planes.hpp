#pragma once
// Planes and plane-to-plane maps used to tie cameras to screens:
//  - SVD plane fit of 3-D points (seed 003 §3.3);
//  - the 2x4 least-squares world -> screen map A (seed 003 §3.4);
//  - the four-point projective map camera -> screen (seed 002 §2.1.4 and its Warper:
//    square-to-quad transforms composed), and an N-point RANSAC homography.
#include <vector>

#include <opencv2/core.hpp>

namespace handsight::geometry {

/// n . x + d = 0 with |n| = 1.
struct Plane {
  cv::Vec3d normal{0, 0, 1};
  double d = 0;
  double signed_distance(const cv::Point3d& p) const { return normal.dot(cv::Vec3d(p.x, p.y, p.z)) + d; }
  cv::Point3d project(const cv::Point3d& p) const;  ///< foot of the perpendicular
};

/// Seed 003 §3.3: stacks [x y z 1] rows and takes the right singular vector of the smallest
/// singular value (rescaled so |n| = 1). The points are centred and scaled first for
/// conditioning (the solution is the same plane). `rms` gets the RMS point-plane distance.
/// Throws InputError for fewer than 3 points or collinear points.
Plane fit_plane(const std::vector<cv::Point3d>& points, double* rms = nullptr);

/// Seed 003 §3.4: screen = A [P; 1], A is 2x4, solved by least squares over N >= 4 points
/// (A^T = (Q^T Q)^-1 Q^T b).
struct WorldToScreenMap {
  cv::Matx<double, 2, 4> A = cv::Matx<double, 2, 4>::zeros();
  cv::Point2d map(const cv::Point3d& world) const;
  /// rms: RMS screen error over the fitting points. Throws InputError when N < 4, sizes
  /// differ or the points are degenerate (all collinear).
  static WorldToScreenMap fit(const std::vector<cv::Point3d>& world, const std::vector<cv::Point2d>& screen,
                              double* rms = nullptr);
};

/// A projective map of the plane (3x3 homography, h33 = 1).
struct PlaneMap {
  cv::Matx33d H = cv::Matx33d::eye();
  cv::Point2d map(const cv::Point2d& p) const;
  std::vector<cv::Point2d> map(const std::vector<cv::Point2d>& p) const;
  PlaneMap inverse() const;
};

/// Seed 002 Warper: maps the unit square to quad (x0,y0)..(x3,y3) given in the order
/// (0,0) (1,0) (0,1) (1,1) — "left-top right-top left-bottom right-bottom".
PlaneMap square_to_quad(const std::vector<cv::Point2d>& quad);
/// The Warper's OutCalc: src quad -> unit square -> dst quad. Maps the four points exactly.
/// Points in the order left-top, right-top, left-bottom, right-bottom. Throws InputError
/// unless both hold 4 points with no three collinear.
PlaneMap four_point_map(const std::vector<cv::Point2d>& src, const std::vector<cv::Point2d>& dst);

/// N >= 4 correspondences: 4 -> four_point_map; more -> cv::findHomography(RANSAC, then
/// refined on the inliers). `inliers` (optional) flags the points used.
PlaneMap fit_plane_map(const std::vector<cv::Point2d>& src, const std::vector<cv::Point2d>& dst,
                       double ransac_threshold_px = 3.0, std::vector<uchar>* inliers = nullptr);

}  // namespace handsight::geometry
