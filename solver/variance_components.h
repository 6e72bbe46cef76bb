// Variance-component estimation (Foerstner 1979; Koch, "Parameter Estimation and Hypothesis Testing in Linear
// Models"): at a solution, every noise group's variance is re-estimated from its residuals and their
// redundancy numbers, so that the declared noise is a starting point, not the answer. One step here; the
// solver iterates it with re-solves until every estimable group's factor is 1.
#pragma once

#include <vector>

#include "solver/noise.h"
#include "solver/normal_equations.h"

namespace cellcal {

// Re-estimates `noise` from the residuals and redundancy numbers of `normal` (evaluated on `built`, a problem
// without robust loss); `declared` gives the reported declared values. Returns every group's estimate and
// sets `max_change` to the largest relative change of an estimable group's variance.
std::vector<NoiseGroupEstimate> EstimateVarianceComponents(const CellProblem& problem,
                                                           const BuiltProblem& built,
                                                           const NormalEquations& normal,
                                                           const NoiseModel& declared,
                                                           NoiseModel* noise,
                                                           double* max_change);

}  // namespace cellcal
