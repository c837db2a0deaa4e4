#pragma once
// Portable random draws for the simulator (the standard distributions are implementation-
// defined; these give the same numbers with any standard library).
#include <cmath>
#include <cstdint>
#include <random>

namespace handsight::sim::rnd {

inline double u01(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * (1.0 / 9007199254740992.0); }
inline double uniform(std::mt19937_64& g, double lo, double hi) { return lo + (hi - lo) * u01(g); }
inline int integer(std::mt19937_64& g, int lo, int hi_inclusive) {
  return lo + static_cast<int>(g() % static_cast<uint64_t>(hi_inclusive - lo + 1));
}
inline double normal(std::mt19937_64& g) {  // Box-Muller
  const double a = u01(g), b = u01(g);
  return std::sqrt(-2.0 * std::log(1.0 - a)) * std::cos(6.283185307179586 * b);
}
inline bool chance(std::mt19937_64& g, double p) { return u01(g) < p; }

}  // namespace handsight::sim::rnd
