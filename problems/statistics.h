// Quantiles of the distributions the engine tests against: the chi-square distribution, for the variance
// components, the verdict and the Monte Carlo bands (and the localisation's).
#pragma once

namespace cellcal {

// Quantile of the standard normal distribution, p in (0, 1).
double NormalQuantile(double p);
// Quantile of the chi-square distribution with k degrees of freedom, p in (0, 1) (Wilson-Hilferty: within
// 1 % for k >= 10, a few % down to k = 3; at k = 1 and p = 0.999 3 % high).
double ChiSquareQuantile(double p, double k);

}  // namespace cellcal
