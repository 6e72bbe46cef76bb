// The result file of `cellcal solve`: the schema of truth.yaml (format, kind: result, frames) plus the
// solver's report: termination and cost, reprojection RMS per camera, target and snapshot, the correction
// applied to each robot pose, and the observations dropped as outliers (docs/format.md).
#pragma once

#include <string>

#include "io/atomic_file.h"
#include "solver/bundle_adjustment.h"
#include "solver/covariance.h"
#include "solver/cross_validation.h"
#include "solver/verdict.h"

namespace cellcal {

// What a result file holds besides the solve itself; any may be null (not computed).
struct ResultExtras {
  const CovarianceReport* covariance = nullptr;
  const std::vector<PointUncertainty>* points = nullptr;
  const CrossValidationResult* cross_validation = nullptr;
  double covariance_inflation = 1.0;  // the factor the covariance was scaled by (--inflate_covariance)
  const Verdict* verdict = nullptr;
  const DropInfluence* drops = nullptr;       // the weight of what was dropped (written when weighed)
  const ModelCheck* model_check = nullptr;    // the held intrinsics against refining them (written when run)
  const TargetScale* target_scale = nullptr;  // the targets' sizes against the robot (written when run)
};

// The frames of `result` carry their covariance when set.
std::string ResultYamlText(const SolveResult& result,
                           const std::string& dataset_dir,
                           const ResultExtras& extras);

}  // namespace cellcal
