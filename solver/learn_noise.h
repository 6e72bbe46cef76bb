// The noise learned from the data within a solve (solve_stages.h, SettleNoiseAndOutliers).
#pragma once

#include "solver/solve_state.h"

namespace cellcal {

// The variance components iterated with re-solves until they settle, then the groups the data confirm held
// at their declared values and the others estimated again, until no more is confirmed.
void LearnNoise(SolveState* state);

// The same from the noise learned so far (on a subset of the snapshots), on every observation: the groups it
// held start held and are tested again (released where all the data refute their declared value), the others
// are estimated from where they are until they settle.
void RefineNoise(SolveState* state);

}  // namespace cellcal
