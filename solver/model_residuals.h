// The reprojection errors under the whole model of a solve: the frames' chains and, where the parameter
// table has them, the cameras' clock offsets (the target moved along its motion) and the views' own effects.
// Outlier rejection, residual statistics, the residual-structure test and the verdict read these, so that
// what the model explains is not called an error.
#pragma once

#include <vector>

#include "problems/cell_problem.h"
#include "solver/parameter_table.h"

namespace cellcal {

// Per view: the pose its camera_from_target is multiplied by on the target side (identity where the table
// holds neither a clock offset for its camera nor an effect of its own).
std::vector<Pose> ViewCorrections(const CellProblem& problem, const ParameterTable& values);

// observed - predicted pixels (px) of every observation under the table's values and these intrinsics.
// Without `view_effects`, the views' own random effects are left out: the errors of the model's systematic
// part (chains and clocks), what the residual statistics and the verdict's misfit checks report; outlier
// rejection keeps them in.
std::vector<Eigen::Vector2d> ModelReprojectionErrors(const CellProblem& problem,
                                                     const ParameterTable& values,
                                                     const std::vector<CameraIntrinsics>& intrinsics,
                                                     bool view_effects = true);

}  // namespace cellcal
