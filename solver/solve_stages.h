// The stages of the joint bundle adjustment (docs/solver.md), each a function of the solve's state
// (solve_state.h), in the order SolveBundleAdjustment runs them:
//   CheckSolvable       the options, the gauge, the pose conventions and board layouts against the pixels
//   ChooseLearningSubset  a large cell: the snapshots the noise is learned on (subsample.h)
//   Start               the first values (the automatic initialisation or the given start) and the noise
//   CheckObservability  what the data do not determine at the first values
//   RobustPass          a robust solve that outliers cannot drag far (with the noise learned: first under
//                       loose priors, a second opinion on the cameras, misplaced cameras placed again, the
//                       cameras' noise restarted from their robust scale), and the first outlier set
//   SettleNoiseAndOutliers  plain solves, the noise learned (LearnNoise) and the outlier set chosen again,
//                       until the outlier set stops changing
//   ModelSharedErrors   the residual structure measured; with the noise learned, the cameras whose views
//                       share errors get a per-view effect (SolveOptions::view_effect) and the noise is
//                       learned again with it
//   FinishOnEverySnapshot  after learning on a subset: a robust solve over every observation with the learned
//                       noise, the outliers of all of them, plain solves until the kept set stops changing
//   Finish              observability of the answer, the result's statistics, the drop gate
#pragma once

#include "solver/solve_state.h"

namespace cellcal {

void CheckSolvable(SolveState* state);
void ChooseLearningSubset(SolveState* state);
void Start(SolveState* state);
void CheckObservability(SolveState* state);
void RobustPass(SolveState* state);
void SettleNoiseAndOutliers(SolveState* state);
void ModelSharedErrors(SolveState* state);
void FinishOnEverySnapshot(SolveState* state);
void Finish(SolveState* state);

}  // namespace cellcal
