// The covariance inflated by the held-out calibration factor (`cellcal solve --inflate_covariance`): when
// cross-validation finds the prediction errors larger than the sigmas say (a calibration factor above 1), the
// reported sigmas are scaled by that factor, the covariances by its square, so they are honest on data like
// the held-out snapshots. Kept apart from the covariance itself, which is computed from the noise model
// alone.
#pragma once

#include "solver/bundle_adjustment.h"
#include "solver/covariance.h"
#include "solver/cross_validation.h"

namespace cellcal {

// The factor the sigmas are scaled by: the cross-validation's calibration factor when `inflate` is asked, the
// cross-validation could predict held-out points and the factor is above 1; else 1.
double CovarianceInflation(const CrossValidationResult* cross_validation, bool inflate);

// Sigmas scaled by `factor`, covariances by its square: every block and the joint static covariance.
void InflateCovariance(double factor, CovarianceReport* covariance);

// Every estimated frame of the result carries its (possibly inflated) covariance, for the result file.
void AttachFrameCovariances(const CovarianceReport& covariance, SolveResult* result);

}  // namespace cellcal
