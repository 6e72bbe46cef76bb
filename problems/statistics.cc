// Implementation of the quantiles (see statistics.h).
#include "problems/statistics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cellcal {

double NormalQuantile(double p) {
  if (!(p > 0 && p < 1)) throw std::invalid_argument("NormalQuantile: p must be in (0, 1)");
  // Bisection on the normal tail, 0.5 erfc(-z / sqrt 2), to 1e-12 over |z| < 40.
  double lo = -40, hi = 40;
  for (int i = 0; i < 200 && hi - lo > 1e-12; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double ChiSquareQuantile(double p, double k) {
  const double z = NormalQuantile(p);
  const double a = 2.0 / (9.0 * k);
  // Wilson-Hilferty: below a few degrees of freedom the far lower tail's cube root turns negative; the
  // quantile is then 0.
  return k * std::pow(std::max(0.0, 1.0 - a + z * std::sqrt(a)), 3);
}

}  // namespace cellcal
