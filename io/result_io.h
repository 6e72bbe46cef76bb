// The result file of `cellcal solve`: the schema of truth.yaml (format, kind: result, frames) plus the
// solver's report: termination and cost, reprojection RMS per camera, target and snapshot, the correction
// applied to each robot pose, and the observations dropped as outliers (docs/format.md).
#pragma once

#include <string>

#include "io/atomic_file.h"
#include "solver/bundle_adjustment.h"
#include "solver/covariance.h"

namespace cellcal {

// `covariance` and `points` may be null (not computed). The frames of `result` carry their covariance when
// set.
std::string ResultYamlText(const SolveResult& result,
                           const std::string& dataset_dir,
                           const CovarianceReport* covariance,
                           const std::vector<PointUncertainty>* points);

}  // namespace cellcal
