// Rig geometry: rotations, planes mapped through a camera's rays, the scenes' stereo rigs.
#include "handsight/sim/engine/rig.hpp"

#include <cmath>

namespace handsight::sim {

cv::Matx33d rig_rotation_deg(double rx, double ry, double rz) {
  const double a = rx * CV_PI / 180, b = ry * CV_PI / 180, c = rz * CV_PI / 180;
  const cv::Matx33d Rx(1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a));
  const cv::Matx33d Ry(std::cos(b), 0, std::sin(b), 0, 1, 0, -std::sin(b), 0, std::cos(b));
  const cv::Matx33d Rz(std::cos(c), -std::sin(c), 0, std::sin(c), std::cos(c), 0, 0, 0, 1);
  return Rz * Ry * Rx;
}

cv::Matx33d look_rotation(const cv::Vec3d& forward, const cv::Vec3d& up) {
  // Columns are the new frame's x (right), y (down), z (forward) axes.
  const cv::Vec3d z = cv::normalize(forward);
  cv::Vec3d x = cv::normalize((-up).cross(z));
  const cv::Vec3d y = z.cross(x);
  return cv::Matx33d(x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]);
}

PlaneMap map_plane(const Rasterizer& view, const cv::Point3d& origin, const cv::Vec3d& au, const cv::Vec3d& av) {
  PlaneMap m;
  const cv::Size s = view.size();
  m.u.create(s, CV_32FC1);
  m.v.create(s, CV_32FC1);
  m.z.create(s, CV_32FC1);
  const cv::Vec3d O = to_vec(origin), n = au.cross(av);
  const double nO = n.dot(O);
  // Solve X - O = u au + v av in the least-squares sense (exact on the plane).
  const double g11 = au.dot(au), g12 = au.dot(av), g22 = av.dot(av), det = g11 * g22 - g12 * g12;
  for (int y = 0; y < s.height; ++y) {
    auto* ur = m.u.ptr<float>(y);
    auto* vr = m.v.ptr<float>(y);
    auto* zr = m.z.ptr<float>(y);
    for (int x = 0; x < s.width; ++x) {
      const cv::Vec3f& r = view.ray(x, y);
      const cv::Vec3d d(r[0] / r[2], r[1] / r[2], 1.0);  // z = 1, so the hit's t is its camera z
      const double nd = n.dot(d);
      const double t = std::abs(nd) > 1e-12 ? nO / nd : -1;
      if (t <= 0) {
        ur[x] = vr[x] = -1e6f;
        zr[x] = 0;
        continue;
      }
      const cv::Vec3d q = d * t - O;
      const double b1 = q.dot(au), b2 = q.dot(av);
      ur[x] = static_cast<float>((g22 * b1 - g12 * b2) / det);
      vr[x] = static_cast<float>((g11 * b2 - g12 * b1) / det);
      zr[x] = static_cast<float>(t);
    }
  }
  return m;
}

StereoRig make_stereo_rig(cv::Size size, double hfov_deg, double baseline_mm, double toe_in_deg, int variant) {
  StereoRig rig;
  rig.left = CameraModel::from_hfov(size, hfov_deg);
  rig.right = rig.left;
  const double s = size.width / 640.0;
  const double v = variant % 2 == 0 ? 1.0 : -1.0;
  // Per-camera lens distortion and small intrinsic differences, as a real pair has.
  rig.left.dist = {-0.11 * v, 0.045, 0.0006, -0.0004, 0.0};
  rig.right.dist = {-0.085, 0.03 * v, -0.0005, 0.0007, -0.004};
  rig.left.K(0, 2) += 3.5 * s;
  rig.left.K(1, 2) -= 2.0 * s;
  rig.right.K(0, 0) *= 1.007;
  rig.right.K(1, 1) *= 1.006;
  rig.right.K(0, 2) -= 4.0 * s;
  rig.right.K(1, 2) += 2.5 * s;
  // Left camera turned inwards (towards +x) by toe_in, right camera by -toe_in (about y).
  const cv::Matx33d Rl = rig_rotation_deg(0.15, toe_in_deg, 0.1);    // left camera -> rig frame
  const cv::Matx33d Rr = rig_rotation_deg(-0.1, -toe_in_deg, -0.2);  // right camera -> rig frame
  const cv::Vec3d Cl(-baseline_mm / 2, 0, 0), Cr(baseline_mm / 2, 0.4, -0.6);
  // X_rig = Rl X_l + Cl = Rr X_r + Cr  =>  X_r = Rr^T Rl X_l + Rr^T (Cl - Cr).
  rig.R = Rr.t() * Rl;
  rig.T = Rr.t() * (Cl - Cr);
  return rig;
}

}  // namespace handsight::sim
