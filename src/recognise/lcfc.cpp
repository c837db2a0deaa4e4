// LCFC, seed 004 §3.3.1 eq. (1)-(2); see the header for our reading of eq. (2).
#include "handsight/recognise/lcfc.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace handsight::lcfc {

double membership(double d1, double d2, double m) {
  const double e = 2.0 / (m - 1.0);
  double md = 1.0 - std::pow(d1, e);  // the absolute term of eq. (2)
  if (d2 > 0)
    md = std::min(md, 1.0 / (1.0 + std::pow(d1 / d2, e)));
  else if (d2 == 0)
    md = std::min(md, d1 == 0 ? 1.0 : 0.0);  // two clusters at x: undecided
  return std::clamp(md, 0.0, 1.0);
}

int Clusterer::add(const cv::Vec3d& x) {
  // Nearest and second-nearest centre over the centres kept as float arrays (one pass).
  int j1 = -1, j2 = -1;
  float q1 = std::numeric_limits<float>::infinity(), q2 = q1;
  const float x0 = static_cast<float>(x[0]), x1 = static_cast<float>(x[1]), x2 = static_cast<float>(x[2]);
  const int n = static_cast<int>(cx_.size());
  for (int j = 0; j < n; ++j) {
    const float a = x0 - cx_[static_cast<size_t>(j)], b = x1 - cy_[static_cast<size_t>(j)],
                c = x2 - cz_[static_cast<size_t>(j)];
    const float q = a * a + b * b + c * c;
    if (q < q2) {
      if (q < q1) {
        q2 = q1, j2 = j1;
        q1 = q, j1 = j;
      } else {
        q2 = q, j2 = j;
      }
    }
  }
  const double d1 = j1 >= 0 ? cv::norm(x - clusters_[static_cast<size_t>(j1)].center) : 0.0;
  const double d2 = j2 >= 0 ? cv::norm(x - clusters_[static_cast<size_t>(j2)].center) : 0.0;
  const bool full = static_cast<int>(clusters_.size()) >= opt_.max_clusters;
  if (j1 < 0 || (!full && (membership(d1, j2 < 0 ? -1.0 : d2, opt_.m) < opt_.md_thr || d1 > opt_.m_thr))) {
    Cluster c;  // a new cluster: Cc = x, Ru = 0
    c.center = x, c.sum = x, c.count = 1;
    clusters_.push_back(c);
    cx_.push_back(x0), cy_.push_back(x1), cz_.push_back(x2);
    return static_cast<int>(clusters_.size()) - 1;
  }
  Cluster& c = clusters_[static_cast<size_t>(j1)];
  c.sum += x;
  ++c.count;
  c.center = c.sum * (1.0 / c.count);  // eq. (1)
  cx_[static_cast<size_t>(j1)] = static_cast<float>(c.center[0]);
  cy_[static_cast<size_t>(j1)] = static_cast<float>(c.center[1]);
  cz_[static_cast<size_t>(j1)] = static_cast<float>(c.center[2]);
  if (!c.frozen) {
    // Condition (1): the input is close to more than one cluster.
    if (j2 >= 0 && d2 <= clusters_[static_cast<size_t>(j2)].radius) c.frozen = true;
    if (d1 > c.radius / 2) ++c.far;
    // Condition (2): the inputs concentrate in the far half of a big radius.
    if (c.radius > opt_.m_thr / 2 && 2 * c.far > c.count) c.frozen = true;
    if (!c.frozen) c.radius = std::max(c.radius, d1);
  }
  return j1;
}

std::vector<Cluster> cluster(const std::vector<cv::Vec3d>& xs, const Options& o) {
  Clusterer c(o);
  for (const auto& x : xs) c.add(x);
  return c.clusters();
}

}  // namespace handsight::lcfc
