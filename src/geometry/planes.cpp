#include "handsight/geometry/planes.hpp"

#include <cmath>

#include <opencv2/calib3d.hpp>

#include "handsight/core/error.hpp"

namespace handsight::geometry {

cv::Point3d Plane::project(const cv::Point3d& p) const {
  const double s = signed_distance(p);
  return {p.x - s * normal[0], p.y - s * normal[1], p.z - s * normal[2]};
}

Plane fit_plane(const std::vector<cv::Point3d>& pts, double* rms) {
  if (pts.size() < 3) throw InputError("plane fit: needs at least 3 points, got " + std::to_string(pts.size()));
  // Conditioning: centre and scale so the 1-column is comparable to the coordinates.
  cv::Point3d m(0, 0, 0);
  for (const auto& p : pts) m += p;
  m *= 1.0 / static_cast<double>(pts.size());
  double spread = 0;
  for (const auto& p : pts) spread += cv::norm(p - m);
  spread /= static_cast<double>(pts.size());
  if (!(spread > 0)) throw InputError("plane fit: all points coincide");
  const double k = 1.0 / spread;
  // Seed 003 §3.3: [x y z 1] (a b c d)^T = 0, solution = right singular vector of the
  // smallest singular value.
  cv::Mat A(static_cast<int>(pts.size()), 4, CV_64F);
  for (size_t i = 0; i < pts.size(); ++i) {
    double* r = A.ptr<double>(static_cast<int>(i));
    r[0] = (pts[i].x - m.x) * k;
    r[1] = (pts[i].y - m.y) * k;
    r[2] = (pts[i].z - m.z) * k;
    r[3] = 1.0;
  }
  cv::Mat w, u, vt;
  cv::SVD::compute(A, w, u, vt, cv::SVD::FULL_UV);
  // Collinear points leave two (near-)zero singular values among the coordinate directions.
  if (w.at<double>(2) < 1e-9 * w.at<double>(0)) throw InputError("plane fit: the points are collinear");
  const double a = vt.at<double>(3, 0), b = vt.at<double>(3, 1), c = vt.at<double>(3, 2), d = vt.at<double>(3, 3);
  // Back to original units: a (x - m) k + ... + d = 0.
  cv::Vec3d n(a * k, b * k, c * k);
  double dd = d - n.dot(cv::Vec3d(m.x, m.y, m.z));
  const double len = cv::norm(n);
  Plane pl;
  pl.normal = n / len;
  pl.d = dd / len;
  if (rms) {
    double s = 0;
    for (const auto& p : pts) s += pl.signed_distance(p) * pl.signed_distance(p);
    *rms = std::sqrt(s / static_cast<double>(pts.size()));
  }
  return pl;
}

cv::Point2d WorldToScreenMap::map(const cv::Point3d& p) const {
  const cv::Vec4d h(p.x, p.y, p.z, 1.0);
  const cv::Vec2d s = A * h;
  return {s[0], s[1]};
}

WorldToScreenMap WorldToScreenMap::fit(const std::vector<cv::Point3d>& world, const std::vector<cv::Point2d>& screen,
                                       double* rms) {
  if (world.size() != screen.size())
    throw InputError("world->screen map: " + std::to_string(world.size()) + " world points but " +
                     std::to_string(screen.size()) + " screen points");
  if (world.size() < 4)
    throw InputError("world->screen map: needs at least 4 points, got " + std::to_string(world.size()));
  // Seed 003 §3.4: Q (2N x 8) [A1^T; A2^T] = b. Points on the screen are coplanar, so
  // Q^T Q is singular in exact arithmetic and (Q^T Q)^-1 Q^T b is ill-posed; the SVD
  // least-squares solution (minimum norm) is the same map on the plane and stays stable.
  const int n = static_cast<int>(world.size());
  cv::Mat Q = cv::Mat::zeros(2 * n, 8, CV_64F), b(2 * n, 1, CV_64F);
  for (int i = 0; i < n; ++i) {
    const double row[4] = {world[i].x, world[i].y, world[i].z, 1.0};
    for (int c = 0; c < 4; ++c) {
      Q.at<double>(2 * i, c) = row[c];
      Q.at<double>(2 * i + 1, 4 + c) = row[c];
    }
    b.at<double>(2 * i) = screen[i].x;
    b.at<double>(2 * i + 1) = screen[i].y;
  }
  cv::Mat w;
  cv::SVD::compute(Q, w);
  if (w.at<double>(5) < 1e-9 * w.at<double>(0))  // rank < 6: fewer than 3 independent directions
    throw InputError("world->screen map: the points are collinear (or coincide)");
  cv::Mat x;
  cv::solve(Q, b, x, cv::DECOMP_SVD);
  WorldToScreenMap m;
  for (int c = 0; c < 4; ++c) {
    m.A(0, c) = x.at<double>(c);
    m.A(1, c) = x.at<double>(4 + c);
  }
  if (rms) {
    double s = 0;
    for (int i = 0; i < n; ++i) {
      const cv::Point2d e = m.map(world[i]) - screen[i];
      s += e.dot(e);
    }
    *rms = std::sqrt(s / n);
  }
  return m;
}

cv::Point2d PlaneMap::map(const cv::Point2d& p) const {
  const cv::Vec3d h = H * cv::Vec3d(p.x, p.y, 1.0);
  return {h[0] / h[2], h[1] / h[2]};
}

std::vector<cv::Point2d> PlaneMap::map(const std::vector<cv::Point2d>& p) const {
  std::vector<cv::Point2d> out;
  out.reserve(p.size());
  for (const auto& q : p) out.push_back(map(q));
  return out;
}

PlaneMap PlaneMap::inverse() const {
  PlaneMap m;
  m.H = H.inv();
  m.H *= 1.0 / m.H(2, 2);
  return m;
}

namespace {

void require_quad(const std::vector<cv::Point2d>& q, const char* what) {
  if (q.size() != 4)
    throw InputError(std::string("four-point map: ") + what + " needs exactly 4 points, got " +
                     std::to_string(q.size()));
  double scale = 0;
  for (const auto& p : q) scale = std::max(scale, std::max(std::fabs(p.x), std::fabs(p.y)));
  scale = std::max(scale, 1e-12);
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j)
      for (int k = j + 1; k < 4; ++k) {
        const cv::Point2d a = q[j] - q[i], b = q[k] - q[i];
        if (std::fabs(a.cross(b)) < 1e-10 * scale * scale)
          throw InputError(std::string("four-point map: three ") + what + " points are collinear");
      }
}

}  // namespace

PlaneMap square_to_quad(const std::vector<cv::Point2d>& q) {
  // Seed 002 Warper.DoComputationQuad (Heckbert's square-to-quad), corners (0,0) (1,0)
  // (1,1) (0,1) -> q[0] q[1] q[2] q[3]; its 4x4 row-vector matrix is H^T padded.
  const double x0 = q[0].x, y0 = q[0].y, x1 = q[1].x, y1 = q[1].y, x2 = q[2].x, y2 = q[2].y, x3 = q[3].x, y3 = q[3].y;
  const double dx1 = x1 - x2, dy1 = y1 - y2, dx2 = x3 - x2, dy2 = y3 - y2;
  const double sx = x0 - x1 + x2 - x3, sy = y0 - y1 + y2 - y3;
  const double den = dx1 * dy2 - dx2 * dy1;
  const double g = (sx * dy2 - dx2 * sy) / den, h = (dx1 * sy - sx * dy1) / den;
  const double a = x1 - x0 + g * x1, b = x3 - x0 + h * x3, c = x0;
  const double d = y1 - y0 + g * y1, e = y3 - y0 + h * y3, f = y0;
  PlaneMap m;
  m.H = cv::Matx33d(a, b, c, d, e, f, g, h, 1.0);
  return m;
}

PlaneMap four_point_map(const std::vector<cv::Point2d>& src, const std::vector<cv::Point2d>& dst) {
  require_quad(src, "source");
  require_quad(dst, "destination");
  // Order left-top, right-top, left-bottom, right-bottom -> the Warper's cyclic order.
  const std::vector<cv::Point2d> s{src[0], src[1], src[3], src[2]}, d{dst[0], dst[1], dst[3], dst[2]};
  // Warper.OutCalc: MatSrc = quad->square (adjoint inverse), MatDst = square->quad.
  PlaneMap m;
  m.H = square_to_quad(d).H * square_to_quad(s).inverse().H;
  m.H *= 1.0 / m.H(2, 2);
  return m;
}

PlaneMap fit_plane_map(const std::vector<cv::Point2d>& src, const std::vector<cv::Point2d>& dst, double thr,
                       std::vector<uchar>* inliers) {
  if (src.size() != dst.size())
    throw InputError("plane map: " + std::to_string(src.size()) + " source but " + std::to_string(dst.size()) +
                     " destination points");
  if (src.size() < 4) throw InputError("plane map: needs at least 4 point pairs, got " + std::to_string(src.size()));
  if (src.size() == 4) {
    if (inliers) inliers->assign(4, 1);
    return four_point_map(src, dst);
  }
  std::vector<uchar> mask;
  cv::Mat H = cv::findHomography(src, dst, cv::RANSAC, thr, mask, 2000, 0.999);
  if (H.empty()) throw InputError("plane map: no homography fits the points (degenerate configuration)");
  PlaneMap m;
  m.H = cv::Matx33d(H.ptr<double>());
  if (inliers) *inliers = mask;
  return m;
}

}  // namespace handsight::geometry
