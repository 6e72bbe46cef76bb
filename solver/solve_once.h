// One Ceres solve of the joint problem from the current values (a round of the staged solve): the problem
// built for solving, the per-snapshot blocks eliminated by the Schur complement where they are independent,
// the options' tolerances and threads, and what the round found.
#pragma once

#include <ceres/solver.h>

#include <chrono>
#include <string>
#include <vector>

#include "solver/noise.h"
#include "solver/parameter_table.h"
#include "solver/solve_options.h"

namespace cellcal {

struct Round {
  ceres::Solver::Summary summary;
  long residuals = 0, parameters = 0;  // the measurements' rows, the free tangent dimensions
  std::string linear_solver;
  double build_seconds = 0, solve_seconds = 0;
};

double SecondsSince(std::chrono::steady_clock::time_point t);

// The `round` of a solve outside the counted rounds (a trial whose answer is kept only when it is better).
constexpr int kTrialSolve = -1;

// Solves from `values` (which it moves to the solution) under `noise`, `dropped` observations left out;
// `round` numbers the progress lines ("trial" for kTrialSolve): one line when the solve ends, and one a
// second while a long one runs.
Round SolveOnce(const CellProblem& problem,
                const SolveOptions& options,
                const NoiseModel& noise,
                ParameterTable* values,
                const std::vector<char>& dropped,
                int round);

}  // namespace cellcal
