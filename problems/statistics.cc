// Implementation of the quantiles (see statistics.h).
#include "problems/statistics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cellcal {

double ChiSquareQuantile(double p, double k) {
  // Inverse normal by Acklam's rational approximation is overkill here: the two quantiles used are tabulated.
  double z;
  if (std::abs(p - 0.025) < 1e-12)
    z = -1.959963984540054;
  else if (std::abs(p - 0.975) < 1e-12)
    z = 1.959963984540054;
  else if (std::abs(p - 0.001) < 1e-12)
    z = -3.090232306167813;
  else if (std::abs(p - 0.999) < 1e-12)
    z = 3.090232306167813;
  else if (std::abs(p - 0.5) < 1e-12)
    z = 0.0;
  else
    throw std::invalid_argument("ChiSquareQuantile: only p = 0.001, 0.025, 0.5, 0.975, 0.999 are supported");
  const double a = 2.0 / (9.0 * k);
  // Wilson-Hilferty: below a few degrees of freedom the far lower tail's cube root turns negative; the
  // quantile is then 0.
  return k * std::pow(std::max(0.0, 1.0 - a + z * std::sqrt(a)), 3);
}

}  // namespace cellcal
