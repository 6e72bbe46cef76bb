// Starting intrinsics for a joint refine (solve --refine_intrinsics): Zhang's method through OpenCV's
// calibrateCamera on each camera's views of planar targets. The solver calls it before its first solve, so it
// uses nothing of the solver (the intrinsic calibration, which does, is intrinsic_calibration.h).
#pragma once

#include <string>
#include <vector>

#include "problems/camera_model.h"
#include "problems/cell_problem.h"

namespace cellcal {

// Starting intrinsics for a joint refine (solve --refine_intrinsics): per camera, Zhang's method (OpenCV's
// calibrateCamera from the declared values, the camera's model kept) on its views of planar targets, used
// where it explains the pixels at least twice as well as the declared intrinsics do (nominal values far off
// put a PnP start out of reach); the declared intrinsics elsewhere. `log` gets a line per camera started so.
std::vector<CameraIntrinsics> IntrinsicsStart(const CellProblem& problem, std::vector<std::string>* log);

}  // namespace cellcal
