// The covariance inflated by the held-out calibration factor (solver/covariance_scaling.h).
#include "solver/covariance_scaling.h"

namespace cellcal {

double CovarianceInflation(const CrossValidationResult* cv, bool inflate) {
  if (inflate && cv && cv->applicable() && cv->calibration_factor > 1.0) return cv->calibration_factor;
  return 1.0;
}

void InflateCovariance(double factor, CovarianceReport* cov) {
  const double f2 = factor * factor;
  cov->static_covariance *= f2;
  for (BlockCovariance& b : cov->blocks) b.covariance *= f2;
}

void AttachFrameCovariances(const CovarianceReport& cov, SolveResult* r) {
  for (int i = 0; i < r->problem->num_frames(); ++i)
    if (const BlockCovariance* b = cov.Find(FrameId(i))) r->frames.frames[i].covariance = b->covariance;
}

}  // namespace cellcal
