#include "handsight/geometry/triangulation.hpp"

#include <cmath>

#include <opencv2/calib3d.hpp>

#include "handsight/core/error.hpp"

namespace handsight::geometry {

cv::Point3d triangulate_dlt(const cv::Matx34d& P1, const cv::Matx34d& P2, const cv::Point2d& x1,
                            const cv::Point2d& x2) {
  // Each view gives two rows of A X = 0: x * P.row(2) - P.row(0), y * P.row(2) - P.row(1).
  cv::Matx44d A;
  for (int c = 0; c < 4; ++c) {
    A(0, c) = x1.x * P1(2, c) - P1(0, c);
    A(1, c) = x1.y * P1(2, c) - P1(1, c);
    A(2, c) = x2.x * P2(2, c) - P2(0, c);
    A(3, c) = x2.y * P2(2, c) - P2(1, c);
  }
  cv::Matx41d w;
  cv::Matx44d u, vt;
  cv::SVD::compute(A, w, u, vt, cv::SVD::FULL_UV);
  const double h = vt(3, 3);
  if (std::fabs(h) < 1e-300) return {0, 0, 1e12};  // point at infinity (parallel rays)
  return {vt(3, 0) / h, vt(3, 1) / h, vt(3, 2) / h};
}

cv::Point3d midpoint_of_rays(const cv::Point3d& c1, const cv::Vec3d& d1, const cv::Point3d& c2, const cv::Vec3d& d2,
                             double* gap) {
  // Closest points c1 + s d1 and c2 + t d2 satisfy (p1 - p2) . d1 = (p1 - p2) . d2 = 0.
  const cv::Vec3d w0(c1.x - c2.x, c1.y - c2.y, c1.z - c2.z);
  const double a = d1.dot(d1), b = d1.dot(d2), c = d2.dot(d2), d = d1.dot(w0), e = d2.dot(w0);
  const double denom = a * c - b * b;
  double s, t;
  if (denom <= 1e-14 * a * c) {  // parallel: fix a far point on ray 1
    s = 1e6 / std::sqrt(a);
    t = (b * s + e) / c;
  } else {
    s = (b * e - c * d) / denom;
    t = (a * e - b * d) / denom;
  }
  const cv::Vec3d p1 = cv::Vec3d(c1.x, c1.y, c1.z) + s * d1, p2 = cv::Vec3d(c2.x, c2.y, c2.z) + t * d2;
  if (gap) *gap = cv::norm(p1 - p2);
  const cv::Vec3d m = 0.5 * (p1 + p2);
  return {m[0], m[1], m[2]};
}

RigTriangulator::RigTriangulator(const StereoRig& rig) : rig_(rig) {
  P1_ = cv::Matx34d(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) P2_(r, c) = rig.R(r, c);
    P2_(r, 3) = rig.T[r];
  }
  Rt_ = rig.R.t();
  const cv::Vec3d cr = -(Rt_ * rig.T);
  right_centre_ = {cr[0], cr[1], cr[2]};
}

cv::Point3d RigTriangulator::dlt(const cv::Point2d& l, const cv::Point2d& r) const {
  const cv::Point3d nl = rig_.left.ray(l), nr = rig_.right.ray(r);
  return triangulate_dlt(P1_, P2_, {nl.x, nl.y}, {nr.x, nr.y});
}

cv::Point3d RigTriangulator::midpoint(const cv::Point2d& l, const cv::Point2d& r, double* gap) const {
  const cv::Point3d nl = rig_.left.ray(l), nr = rig_.right.ray(r);
  const cv::Vec3d dr = Rt_ * cv::Vec3d(nr.x, nr.y, 1.0);
  return midpoint_of_rays({0, 0, 0}, cv::Vec3d(nl.x, nl.y, 1.0), right_centre_, dr, gap);
}

std::vector<cv::Point3d> RigTriangulator::dlt(const std::vector<cv::Point2d>& l,
                                              const std::vector<cv::Point2d>& r) const {
  if (l.size() != r.size()) throw InputError("triangulation: left and right point lists differ in length");
  std::vector<cv::Point3d> out;
  out.reserve(l.size());
  for (size_t i = 0; i < l.size(); ++i) out.push_back(dlt(l[i], r[i]));
  return out;
}

cv::Point3d triangulate_rectified(const cv::Matx44d& Q, const cv::Point2d& p, double disparity) {
  const cv::Vec4d h = Q * cv::Vec4d(p.x, p.y, disparity, 1.0);
  return {h[0] / h[3], h[1] / h[3], h[2] / h[3]};
}

}  // namespace handsight::geometry
