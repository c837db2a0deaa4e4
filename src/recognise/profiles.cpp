// Hand-joint profiles: seed 004 eq. (4), Fig. 8 (d) and Fig. 19.
#include "handsight/recognise/profiles.hpp"

#include <cmath>

namespace handsight::profiles {

double phase(int i) {
  // Seed §4.1: 0, pi/6, pi/4, pi/3, pi/2, 2pi/3, 3pi/4, 5pi/6, ... (then the same past pi).
  static constexpr double k[16] = {0,   1.0 / 6, 1.0 / 4, 1.0 / 3, 1.0 / 2, 2.0 / 3, 3.0 / 4, 5.0 / 6,
                                   1.0, 7.0 / 6, 5.0 / 4, 4.0 / 3, 3.0 / 2, 5.0 / 3, 7.0 / 4, 11.0 / 6};
  return M_PI * (k[i % 16] + 2.0 * (i / 16));
}

double sample(const std::vector<Feature>& f, double t) {
  double s = 0;
  for (size_t i = 0; i < f.size(); ++i)
    s += f[i].amplitude * std::sin(2 * M_PI * f[i].frequency * t + phase(static_cast<int>(i)));
  return s;
}

void synthesize(const std::vector<Feature>& f, const Options& o, std::vector<float>& out) {
  out.resize(static_cast<size_t>(o.samples));
  for (int n = 0; n < o.samples; ++n) out[static_cast<size_t>(n)] = static_cast<float>(sample(f, n * o.t1));
}

}  // namespace handsight::profiles
