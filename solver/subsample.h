// Which snapshots a large cell's noise, first outliers and model are learned on: an evenly spread subset that
// keeps every camera's noise group well redundant, enough snapshots for the robot's, and every estimated
// frame observed; every snapshot where the cell is small or a model needs them all (docs/solver.md §7.1).
#pragma once

#include <vector>

#include "problems/cell_problem.h"
#include "solver/solve_options.h"

namespace cellcal {

struct Subsample {
  std::vector<char> snapshot_in;  // per snapshot: learned on (empty: every snapshot)
  std::vector<char> excluded;     // per observation: of a snapshot outside the subset
  int snapshots = 0;              // snapshots learned on
  long observations = 0;          // observations learned on
  bool used() const { return !snapshot_in.empty(); }
  // While learning (`excluded` not yet cleared): a frame of a snapshot outside the subset, an observation of
  // one.
  bool Excludes(const FrameInfo& frame) const {
    return !excluded.empty() && frame.per_snapshot() && !snapshot_in[frame.snapshot];
  }
  bool Excludes(int observation) const { return !excluded.empty() && excluded[observation]; }
};

// The subset, taken along a golden-ratio sequence through the snapshots (every prefix spread over the whole
// run), then topped up where an estimated frame has too few views. Empty where the options say so, the
// cell is small (the subset would be more than options.subsample.max_fraction of it), or the clock model
// needs every snapshot (a board's motion between neighbouring snapshots).
Subsample ChooseSubsample(const CellProblem& problem, const SolveOptions& options);

}  // namespace cellcal
