// The stages of the joint bundle adjustment (docs/solver.md), each a function of the solve's state
// (solve_state.h), in the order SolveBundleAdjustment runs them:
//   CheckSolvable       the options, the gauge, the pose conventions and board layouts against the pixels
//   Start               the first values (the automatic initialisation or the given start) and the noise
//   CheckObservability  what the data do not determine at the first values
//   RobustPass          a robust solve that outliers cannot drag far (with the noise learned: first under
//                       loose priors, a second opinion on the cameras, misplaced cameras placed again, the
//                       cameras' noise restarted from their robust scale), and the first outlier set
//   SettleNoiseAndOutliers  plain solves, the noise learned (LearnNoise) and the outlier set chosen again,
//                       until the outlier set stops changing
//   Finish              observability of the answer, the result's statistics, the drop gate
#pragma once

#include <string>
#include <vector>

#include "solver/solve_state.h"

namespace cellcal {

void CheckSolvable(SolveState* state);
void Start(SolveState* state);
void CheckObservability(SolveState* state);
void RobustPass(SolveState* state);
void SettleNoiseAndOutliers(SolveState* state);
void Finish(SolveState* state);

// The variance components iterated with re-solves until they settle, then the groups the data confirm held
// at their declared values and the others estimated again, until no more is confirmed (learn_noise.cc).
void LearnNoise(SolveState* state);

// The robust start's parts (robust_start.cc).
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

// What the (kept) data do not determine at the current values, in the words of the observability analysis
// (`when` prefixed); empty when they determine every frame.
std::vector<std::string> Unobservable(SolveState* state, const std::string& when);

}  // namespace cellcal
