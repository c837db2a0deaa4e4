#pragma once
// Small statistics helpers shared by benches, evaluations and the pipeline report.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace handsight {

/// q in [0,1]; linear interpolation between order statistics; 0 for an empty sample.
double quantile(std::vector<double> v, double q);
inline double median(const std::vector<double>& v) { return quantile(v, 0.5); }
double mean(const std::vector<double>& v);
double stddev(const std::vector<double>& v);

/// A uniform random sample of at most `capacity` values of a stream of any length (Vitter's
/// algorithm R, fixed seed: the same stream gives the same sample), so the quantiles of a run
/// that lasts a week take bounded memory. Holds every value while fewer than capacity came.
class Reservoir {
 public:
  explicit Reservoir(size_t capacity = size_t{1} << 16) : capacity_(capacity) { values_.reserve(capacity); }
  void add(double v);
  const std::vector<double>& values() const { return values_; }
  int64_t seen() const { return seen_; }
  double max() const { return max_; }  ///< of every value seen (0 when none)

 private:
  size_t capacity_;
  std::vector<double> values_;
  int64_t seen_ = 0;
  double max_ = 0;
  uint64_t rng_ = 0x9E3779B97F4A7C15ull;
};

}  // namespace handsight
