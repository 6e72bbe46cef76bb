// The noise learned from the data within a solve (solve_stages.h, SettleNoiseAndOutliers).
#pragma once

#include "solver/solve_state.h"

namespace cellcal {

// The variance components iterated with re-solves until they settle, then the groups the data confirm held
// at their declared values and the others estimated again, until no more is confirmed.
void LearnNoise(SolveState* state);

// The same from the noise learned so far (on a subset of the snapshots): the groups it held stay held, the
// others are estimated again on every observation until they settle. Nothing is done when every group is
// held.
void RefineNoise(SolveState* state);

}  // namespace cellcal
