// LCFC, seed 004 §3.3.1 eq. (1)-(2); see the header for our reading of eq. (2).
#include "handsight/recognise/lcfc.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace handsight::lcfc {

double membership(double d1, double d2, double m) {
  const double e = 2.0 / (m - 1.0);
  double md = 1.0 - std::pow(d1, e);  // the absolute term of eq. (2)
  if (d2 > 0) md = std::min(md, 1.0 / (1.0 + std::pow(d1 / d2, e)));
  else if (d2 == 0) md = std::min(md, d1 == 0 ? 1.0 : 0.0);  // two clusters at x: undecided
  return std::clamp(md, 0.0, 1.0);
}

int Clusterer::add(const cv::Vec3d& x) {
  int j1 = -1, j2 = -1;
  double d1 = std::numeric_limits<double>::infinity(), d2 = d1;
  for (int j = 0; j < static_cast<int>(clusters_.size()); ++j) {
    const double d = cv::norm(x - clusters_[static_cast<size_t>(j)].center);
    if (d < d1) {
      d2 = d1, j2 = j1;
      d1 = d, j1 = j;
    } else if (d < d2) {
      d2 = d, j2 = j;
    }
  }
  const bool full = static_cast<int>(clusters_.size()) >= opt_.max_clusters;
  if (j1 < 0 || (!full && (membership(d1, j2 < 0 ? -1.0 : d2, opt_.m) < opt_.md_thr || d1 > opt_.m_thr))) {
    Cluster c;  // a new cluster: Cc = x, Ru = 0
    c.center = x, c.sum = x, c.count = 1;
    clusters_.push_back(c);
    return static_cast<int>(clusters_.size()) - 1;
  }
  Cluster& c = clusters_[static_cast<size_t>(j1)];
  c.sum += x;
  ++c.count;
  c.center = c.sum * (1.0 / c.count);  // eq. (1)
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
