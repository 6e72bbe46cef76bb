// The noise learned from the data within a solve (solve_stages.h, SettleNoiseAndOutliers).
#pragma once

#include "solver/solve_state.h"

namespace cellcal {

// The variance components iterated with re-solves until they settle, then the groups the data confirm held
// at their declared values and the others estimated again, until no more is confirmed.
void LearnNoise(SolveState* state);

}  // namespace cellcal
