// The robust start of a solve (solve_stages.h, RobustPass): the outlier set at a solution, a second opinion
// on every free camera, misplaced cameras placed again, and declared camera noise that the pixels contradict
// restarted from their robust scale.
#pragma once

#include <vector>

#include "solver/solve_state.h"

namespace cellcal {

// The observations beyond k sigma of the current estimate (a point dropped early comes back if it fits).
std::vector<char> Outliers(const CellProblem& problem,
                           const ParameterTable& values,
                           const NoiseModel& noise,
                           double k);
// A second opinion on each free camera: placed again with the boards it sees from the views at the current
// values; where that puts it elsewhere, the robust solve is run again from there and kept when its cost is
// lower. True when a solution was replaced.
bool SecondOpinionOnCameras(SolveState* state, const NoiseModel& noise);
// Each camera whose pixels a robust solution could not explain placed again from every view; true when one
// moved.
bool ReplaceMisplacedCameras(SolveState* state);
// Every declared camera noise the robust scale contradicts by more than the options' ratio restarted from it.
void RescaleRobustly(SolveState* state);

}  // namespace cellcal
