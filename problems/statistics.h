// Quantiles of the distributions the engine tests against: the chi-square distribution, for the variance
// components, the verdict and the Monte Carlo bands (and the localisation's).
#pragma once

namespace cellcal {

// Quantile of the chi-square distribution with k degrees of freedom, for p = 0.001, 0.025, 0.5, 0.975 or
// 0.999 (Wilson-Hilferty: within 1 % for k >= 10, a few % down to k = 3).
double ChiSquareQuantile(double p, double k);

}  // namespace cellcal
