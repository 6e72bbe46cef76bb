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

// `values` must outlive the problem (it points into them). `dropped` marks observations left out.
BuiltProblem BuildProblem(const CellProblem& problem,
                          const SolveOptions& options,
                          const NoiseModel& noise,
                          ParameterTable* values,
                          const std::vector<char>& dropped,
                          BuildPurpose purpose = BuildPurpose::kAnalysis);

// The unknowns of a solve of `problem` under `options`: every frame's pose at `poses` (a pose per frame),
// then what each residual family registers, starting from `intrinsics` (per camera) and the family's own
// start. Values of blocks `previous` holds are taken from it.
ParameterTable RegisterUnknowns(const CellProblem& problem,
                                const SolveOptions& options,
                                const std::vector<Pose>& poses,
                                const std::vector<CameraIntrinsics>& intrinsics,
                                const ParameterTable* previous = nullptr);

}  // namespace cellcal
