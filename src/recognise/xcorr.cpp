// Cross-correlation of profiles: seed 004 eq. (5)-(6) and the two-stage classifier of Fig. 20.
#include "handsight/recognise/xcorr.hpp"

#include <algorithm>
#include <cmath>

namespace handsight::xcorr {

double ccoef(const float* x, const float* y, size_t n) {
  if (n == 0) return 0;
  double mx = 0, my = 0;
  for (size_t i = 0; i < n; ++i) mx += x[i], my += y[i];
  mx /= static_cast<double>(n), my /= static_cast<double>(n);
  double num = 0, dx = 0, dy = 0;
  for (size_t i = 0; i < n; ++i) {
    const double a = x[i] - mx, b = y[i] - my;
    num += a * b, dx += a * a, dy += b * b;
  }
  const double den = std::sqrt(dx * dy);
  return den > 0 ? num / den : 0.0;
}

double cc_mean(const float* x, const float* y, size_t n) {
  double s = 0;
  for (size_t i = 0; i < n; ++i) s += static_cast<double>(x[i]) * y[i];
  return n ? s / static_cast<double>(n) : 0.0;
}

SeedGrade seed_grade(const float* db, const float* obs, size_t n) {
  SeedGrade g;
  if (n == 0) return g;
  // Fig. 20: CC[d] = Di[d] * FM[d]; count negatives; the minimum of CC (its loop stops one short).
  g.min_cc = 0;
  for (size_t d = 0; d < n; ++d) {
    const double cc = static_cast<double>(db[d]) * obs[d];
    if (cc < 0) ++g.negatives;
    if (d + 1 < n) g.min_cc = std::min(g.min_cc, cc);
  }
  if (g.negatives < 10 && g.min_cc < 0 && g.min_cc >= -0.2) g.score = 0.75;
  if (g.negatives < 10 && g.min_cc < -0.2 && g.min_cc >= -0.4) g.score = 0.5;
  if (g.negatives < 5 && g.min_cc <= 0 && g.min_cc >= -0.05) g.score = ccoef(db, obs, n);  // eq. (6)
  return g;
}

}  // namespace handsight::xcorr
