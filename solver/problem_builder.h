// Builds the Ceres problem of the joint bundle adjustment from a CellProblem and the table of its unknowns:
// every table block with its manifold (exactly known components held by the manifold), then the residual
// blocks of every family (residual_family.h: reprojection, robot pose prior, marker placement prior,
// intrinsics prior, and the options' own). Shared by the solver and by the covariance, which must see
// exactly the same problem.
#pragma once

#include <vector>

#include "problems/cell_problem.h"
#include "solver/noise.h"
#include "solver/parameter_table.h"
#include "solver/residual_family.h"
#include "solver/solve_options.h"

namespace cellcal {

// How foreshortened a view's target is under `poses`: 1 / cos^2 of the view angle (1 without the obliquity
// model).
double ViewForeshortening(const CellProblem& problem,
                          const TargetView& view,
                          const std::vector<Pose>& poses,
                          const NoiseModel& noise);

// `values` must outlive the problem (it points into them). `dropped` marks observations left out.
BuiltProblem BuildProblem(const CellProblem& problem,
                          const SolveOptions& options,
                          const NoiseModel& noise,
                          ParameterTable* values,
                          const std::vector<char>& dropped,
                          BuildPurpose purpose = BuildPurpose::kAnalysis);

}  // namespace cellcal
