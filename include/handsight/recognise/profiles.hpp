#pragma once
// Hand-joint profiles (seed 004 §4.1, eq. (3)-(4), Fig. 8 and Fig. 19):
//   S(t_n) = sum_i A_i * sin(2*pi*f_i*t_n + phi_i),   t_n = t_(n-1) + t1,  n = 1..N
// A_i = the cluster's pixel count / amplitude_norm (the seed's Fig. 8 (d): 30 pixels give
// A = 0.1, so amplitude_norm = 300), f_i = its grey level V in [0, 1], phi_i = 0, pi/6, pi/4,
// pi/3, pi/2, 2pi/3, 3pi/4, 5pi/6, ... (the seed's list, continued by the same multiples of
// pi/6 and pi/4 past pi), clusters ordered by x. Sampled with t1 = 0.5 to N = 42 samples by
// default (the seed's choice), t_1 = 0.
// format1 = the samples; format2 = the (A_i, f_i) list.
#include <vector>

namespace handsight::profiles {

struct Feature {
  double amplitude = 0;  ///< A_i
  double frequency = 0;  ///< f_i
};

struct Options {
  int samples = 42;             ///< N
  double t1 = 0.5;              ///< sampling period
  double amplitude_norm = 300;  ///< pixels per unit amplitude
};

/// phi_i of the i-th feature (0-based), radians.
double phase(int i);
/// format2 -> format1: `out` gets o.samples values.
void synthesize(const std::vector<Feature>& f, const Options& o, std::vector<float>& out);
/// One sample of S at time t (the formula, for tests and plots).
double sample(const std::vector<Feature>& f, double t);

}  // namespace handsight::profiles
