#pragma once
// Small statistics helpers shared by benches, evaluations and the pipeline report.
#include <vector>

namespace handsight {

/// q in [0,1]; linear interpolation between order statistics; 0 for an empty sample.
double quantile(std::vector<double> v, double q);
inline double median(const std::vector<double>& v) { return quantile(v, 0.5); }
double mean(const std::vector<double>& v);
double stddev(const std::vector<double>& v);

}  // namespace handsight
