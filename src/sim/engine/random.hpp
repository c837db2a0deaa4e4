#pragma once
// The simulator's random numbers: one hash (splitmix64's finaliser) for values addressed by
// keys (frame seeds, subject proportions, smooth noise), and portable draws from a seeded
// std::mt19937_64 (the standard distributions are implementation-defined; these give the
// same numbers with any standard library). Draw into named variables, one statement each,
// never two draws as arguments of one call: the order arguments are evaluated in is
// unspecified (GCC goes right to left, clang left to right), and a clang build rendered other
// chessboards than a GCC one. The draws kept GCC's order, so the streams did not change.
#include <cmath>
#include <cstdint>
#include <random>

namespace handsight::sim::rnd {

/// splitmix64's finaliser: a bijective, well-mixed 64-bit hash.
inline uint64_t mix64(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
/// Deterministic value in [-1, 1) for (key, slot); `salt` separates independent families.
inline double hash_signed(uint64_t key, int64_t slot, uint64_t salt) {
  const uint64_t h = mix64(key * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(slot) * 0xD1B54A32D192ED03ull + salt);
  return static_cast<double>(h >> 11) / static_cast<double>(1ull << 53) * 2.0 - 1.0;
}
/// Smooth value noise in [-1, 1]: deterministic in (seed, t), continuous in t (cosine
/// interpolation between hashed values at whole t).
inline double smooth_noise(uint64_t seed, double t) {
  const double f = std::floor(t);
  const auto k = static_cast<int64_t>(f);
  const double a = hash_signed(seed, k, 1), b = hash_signed(seed, k + 1, 1);
  const double s = (1 - std::cos((t - f) * 3.141592653589793)) * 0.5;
  return a + (b - a) * s;
}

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
