// The statistics of a solution, labelled for output: reprojection RMS per camera, target and snapshot, the
// dropped observations, images and snapshots, and the robot corrections (estimated against reported flange
// poses).
#pragma once

#include "solver/solve_result.h"

namespace cellcal {

// Fills `result`'s frames, statistics, drops and robot corrections from its poses, intrinsics and dropped
// set.
void DescribeSolution(const CellProblem& problem, SolveResult* result);

}  // namespace cellcal
