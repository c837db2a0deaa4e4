#pragma once
// Which vector instructions this CPU has, asked once: the hand-vectorised kernels (downsample,
// the white test, the library query) pick their path from these.
namespace handsight {

inline bool cpu_has_avx2() {
  static const bool yes = __builtin_cpu_supports("avx2");
  return yes;
}

inline bool cpu_has_ssse3() {
  static const bool yes = __builtin_cpu_supports("ssse3");
  return yes;
}

}  // namespace handsight
