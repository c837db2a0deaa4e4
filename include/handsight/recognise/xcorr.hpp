#pragma once
// Signal cross-correlation of profiles (seed 004 §4.2, eq. (5)-(6), Fig. 20).
//   eq. (5)  CC(n) = x(n) * y(n)          (the seed's code keeps the product wave, the text
//                                          averages it: we report both)
//   eq. (6)  CCoef = sum (x - mx)(y - my) / sqrt(sum (x - mx)^2 * sum (y - my)^2)
// The seed's two-stage classifier (Fig. 20): count the negative samples of CC(n) and its
// minimum; few negatives and a small minimum give a fixed grade (0.75 / 0.5) or, for the
// best cases (fewer than 5 negatives, minimum in [-0.05, 0]), the coefficient of eq. (6).
#include <cstddef>

namespace handsight::xcorr {

/// Eq. (6); 0 when either signal is constant.
double ccoef(const float* x, const float* y, size_t n);
/// Eq. (5) averaged: (1/N) sum x(n) y(n).
double cc_mean(const float* x, const float* y, size_t n);

struct SeedGrade {
  int negatives = 0;  ///< negative samples of CC(n)
  double min_cc = 0;  ///< minimal amplitude of CC(n)
  double score = 0;   ///< 0 = rejected, 0.5 / 0.75 fixed grades, else eq. (6)
};
/// The seed's Fig. 20 for one database profile `db` and an observed wave `obs`.
SeedGrade seed_grade(const float* db, const float* obs, size_t n);

}  // namespace handsight::xcorr
