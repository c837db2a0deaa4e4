// Kinect-like depth sensor model (seed 004): disparity quantisation, projector shadows,
// edge dropout, noise, range limits.
#include "handsight/sim/engine/depth_sensor.hpp"

#include <algorithm>
#include <cmath>

#include "random.hpp"

namespace handsight::sim {

double DepthSensorModel::quantise(double z) const {
  const double fb = focal_px * baseline_mm;
  const double steps = std::round(fb / z * subpixel);
  return std::round(fb * subpixel / steps);
}

DepthSensor::DepthSensor(const DepthSensorModel& m, cv::Size size, uint64_t seed) : m_(m) {
  std::mt19937_64 g(seed ^ 0xDE97A5E5ull);
  noise_.create(size.height + kMargin, size.width + kMargin, CV_32FC1);
  uniform_.create(size.height + kMargin, size.width + kMargin, CV_32FC1);
  for (auto it = noise_.begin<float>(); it != noise_.end<float>(); ++it) *it = static_cast<float>(rnd::normal(g));
  for (auto it = uniform_.begin<float>(); it != uniform_.end<float>(); ++it) *it = static_cast<float>(rnd::u01(g));
}

void DepthSensor::measure(const cv::Mat& z, cv::Mat& out, uint64_t frame_seed) const {
  CV_Assert(z.type() == CV_32FC1 && z.cols + kMargin == noise_.cols && z.rows + kMargin == noise_.rows);
  const int W = z.cols, H = z.rows;
  out.create(z.size(), CV_16UC1);
  const int ox = static_cast<int>(frame_seed % kMargin), oy = static_cast<int>((frame_seed >> 8) % kMargin);
  const int ux = static_cast<int>((frame_seed >> 16) % kMargin), uy = static_cast<int>((frame_seed >> 24) % kMargin);
  const double fb = m_.focal_px * m_.baseline_mm, sub = m_.subpixel;
  for (int y = 0; y < H; ++y) {
    const float* zr = z.ptr<float>(y);
    const float* zu = z.ptr<float>(std::max(0, y - 1));
    const float* zd = z.ptr<float>(std::min(H - 1, y + 1));
    const float* nr = noise_.ptr<float>(y + oy) + ox;
    const float* rr = uniform_.ptr<float>(y + uy) + ux;
    auto* o = out.ptr<uint16_t>(y);
    for (int x = 0; x < W; ++x) {
      const float zz = zr[x];
      if (!(zz > 0)) {
        o[x] = 0;
        continue;
      }
      // Depth edge: a neighbour much nearer or farther (or nothing).
      const float zl = zr[std::max(0, x - 1)], zri = zr[std::min(W - 1, x + 1)];
      const float jump = static_cast<float>(m_.edge_jump_mm);
      const bool edge = std::abs(zl - zz) > jump || std::abs(zri - zz) > jump || std::abs(zu[x] - zz) > jump ||
                        std::abs(zd[x] - zz) > jump;
      if (edge && rr[x] < m_.edge_dropout) {
        o[x] = 0;
        continue;
      }
      const double steps = std::round((fb / zz + m_.disparity_noise * nr[x]) * sub);
      const double zq = steps > 0 ? fb * sub / steps : 0;
      o[x] = (zq >= m_.min_mm && zq <= m_.max_mm) ? static_cast<uint16_t>(std::lround(zq)) : 0;
    }
    // Projector shadow: the projector sits baseline_mm to the +x side, so a near surface
    // hides the farther surface just to its right by the disparity difference (pixels).
    for (int x = 0; x + 1 < W; ++x) {
      const float zn = zr[x], zf = zr[x + 1];
      if (!(zn > 0) || !(zf > zn + m_.edge_jump_mm)) continue;
      const int width = static_cast<int>(std::lround(fb * (1.0 / zn - 1.0 / zf)));
      for (int k = 1; k <= width && x + k < W; ++k) {
        if (zr[x + k] > 0 && zr[x + k] < zn + m_.edge_jump_mm) break;  // back on the near surface
        o[x + k] = 0;
      }
    }
  }
}

}  // namespace handsight::sim
