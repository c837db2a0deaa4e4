#pragma once
// Online low-complexity constrained fuzzy clustering (LCFC), seed 004 §3.3.1, eq. (1)-(2).
// Inputs are q-dimensional points in [0, 1] (here q = 3: x, y and the V channel of an edge
// pixel, or x, y and depth), fed one by one in a fixed order: the result is deterministic
// for a given order.
//   eq. (1)  Mc_j = (1 / cp_j) * sum of the cp_j inputs assigned to cluster j
//   eq. (2)  Md_ij = min(1 - d1^(2/(m-1)), 1 / (1 + (d1 / d2)^(2/(m-1))))     (m = 2)
// where d1 and d2 are the first and second smallest distances ||x_i - Mc_j|| (with one
// cluster only the first term counts). The seed's typeset eq. (2) is damaged in the text we
// have; this is our reading of it: the fuzzy-c-means membership of the nearest cluster,
// bounded by how close that cluster is in absolute terms. A new cluster is created when
// Md < Md_thr or d1 > M_thr; otherwise the input joins its nearest cluster, whose radius
// grows to d1 unless it has stopped growing under the seed's two conditions: (1) the input is
// also inside another cluster's radius, (2) the inputs of the cluster concentrate in the far
// half of a big radius (more than half of them farther than radius / 2, radius > M_thr / 2).
#include <vector>

#include <opencv2/core.hpp>

namespace handsight::lcfc {

struct Options {
  double md_thr = 0.4;     ///< Md threshold (seed: 0.4-0.5)
  double m_thr = 0.07;     ///< mean-distance threshold (seed: 0.3 coarse, 0.05-0.07 depth, 0.07-0.12 colour)
  double m = 2.0;          ///< weighting exponent (seed: 2)
  int max_clusters = 256;  ///< a bound on work per frame; inputs beyond it join their nearest cluster
};

struct Cluster {
  cv::Vec3d center{0, 0, 0};  ///< Mc, eq. (1)
  cv::Vec3d sum{0, 0, 0};
  int count = 0;        ///< cp: inputs assigned
  double radius = 0;    ///< Ru
  bool frozen = false;  ///< radius no longer grows
  int far = 0;          ///< inputs that fell in the far half of the radius
};

/// Eq. (2) with m = 2 (or any m > 1): membership of the nearest cluster. d2 < 0 = no second.
double membership(double d1, double d2, double m = 2.0);

class Clusterer {
 public:
  explicit Clusterer(Options o = {}) : opt_(o) {}
  void reset() {
    clusters_.clear();
    cx_.clear(), cy_.clear(), cz_.clear();
  }
  /// Feeds one input; returns the index of the cluster it went to.
  int add(const cv::Vec3d& x);
  const std::vector<Cluster>& clusters() const { return clusters_; }
  const Options& options() const { return opt_; }
  void set_options(const Options& o) { opt_ = o; }

 private:
  Options opt_;
  std::vector<Cluster> clusters_;
  std::vector<float> cx_, cy_, cz_;  ///< the centres again, for the nearest-centre search
};

/// All inputs in order through one Clusterer.
std::vector<Cluster> cluster(const std::vector<cv::Vec3d>& xs, const Options& o = {});

}  // namespace handsight::lcfc
