// The joint bundle adjustment: one sparse Ceres problem over every observation of a cell (MODEL.md).
// Parameter blocks for every unknown frame of the CellProblem (camera extrinsics, hand-eye, target offsets,
// object poses per session, board and flange poses per snapshot); reprojection residuals, one block per
// target view; robot pose priors and CAD priors. Solved from the automatic initialisation (or a given start),
// then observations beyond k sigma are dropped and the problem is solved again until nothing more is dropped.
#pragma once

#include <memory>
#include <vector>

#include "problems/cell_problem.h"
#include "solver/solve_options.h"
#include "solver/solve_result.h"

namespace cellcal {

// Solves from the automatic initialisation, or from `start` (a pose per frame of the problem) when given.
// Throws UnsolvableError (gauge, solvability) and InputError (options).
SolveResult SolveBundleAdjustment(std::shared_ptr<const CellProblem> problem,
                                  const SolveOptions& options,
                                  const std::vector<Pose>* start = nullptr);
// The same for a dataset, indexed first.
SolveResult SolveBundleAdjustment(const Dataset& dataset, const SolveOptions& options);

// What the rest of the data say without some of it: `result`'s problem solved again from its values under
// its noise (neither re-estimated nor re-weighted, no outlier rounds), with `dropped` (per observation; its
// own dropped ones included) left out. For cross-validation.
SolveResult RefitWithout(const SolveResult& result, const std::vector<char>& dropped);

}  // namespace cellcal
