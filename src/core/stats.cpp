#include "handsight/core/stats.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace handsight {

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  q = std::clamp(q, 0.0, 1.0);
  const double pos = q * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  const double f = pos - lo;
  return v[lo] * (1 - f) + v[hi] * f;
}

double mean(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  return std::accumulate(v.begin(), v.end(), 0.0) / v.size();
}

double stddev(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / (v.size() - 1));
}

void Reservoir::add(double v) {
  max_ = seen_ == 0 ? v : std::max(max_, v);
  ++seen_;
  if (values_.size() < capacity_) {
    values_.push_back(v);
    return;
  }
  // splitmix64: a slot in [0, seen) for this value; kept when it falls inside the sample.
  uint64_t z = (rng_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  const uint64_t slot = z % static_cast<uint64_t>(seen_);
  if (slot < capacity_) values_[slot] = v;
}

}  // namespace handsight
