// Variance-component estimation (Foerstner 1979; Koch, "Parameter Estimation and Hypothesis Testing in Linear
// Models"): at a solution, every noise group's variance is re-estimated from its residuals and their
// redundancy numbers, so that the declared noise is a starting point, not the answer. One step here, over the
// noise groups table of the built problem; the solve iterates it with re-solves until every estimable
// group's factor is 1 (solve_stages.h).
#pragma once

#include <set>
#include <string>
#include <vector>

#include "solver/noise.h"
#include "solver/normal_equations.h"
#include "solver/solve_options.h"

namespace cellcal {

// What one step is asked to do.
struct VarianceStepOptions {
  // Groups (by index in the built problem's noise groups) held at their declared value; their estimate is
  // still reported.
  std::vector<char> held;
  // Score the robot's and the CAD's factors on the exact information (Helmert's matrix) and give the
  // estimates' sigmas that count how groups trade off, where the problem has at most
  // VarianceOptions::max_helmert_parameters free parameters; otherwise both take its diagonal part (the
  // redundancy numbers alone: a lower bound on the sigmas, and shorter steps). The cameras' two-part steps
  // always take the diagonal part.
  bool exact_information = true;
  // Camera groups (by name) whose oblique part a step of this solve found no longer significant: they keep
  // one component from then on (see CameraScoring).
  std::set<std::string> without_oblique;
};

// What one step found.
struct VarianceStep {
  std::vector<NoiseGroupEstimate> estimates;  // every group with rows, in the table's order
  double max_change = 0;                      // the largest relative change of an estimable group's variance
  double max_change_in_sigmas = 0;            // the same in the estimates' own sigmas (groups not held)
  std::vector<std::string> oblique_dropped;   // camera groups whose oblique part this step left out
};

// Re-estimates `noise` from the residuals and redundancy numbers of `normal` (evaluated on `built`, a problem
// without robust loss); `declared` gives the reported declared values.
VarianceStep EstimateVarianceComponents(const BuiltProblem& built,
                                        const NormalEquations& normal,
                                        const NoiseModel& declared,
                                        const VarianceOptions& options,
                                        const VarianceStepOptions& step,
                                        NoiseModel* noise);

// Whether the data confirm a group's declared value: its estimate has no significant oblique part and its
// variance factor on the declared value lies between the 0.1 % and the 97.5 % quantiles of chi-square(nu) /
// nu that the declared value would give (lopsided: tightening on a chance-low estimate is the harmful error),
// nu the estimate's degrees of freedom (its redundancy, less what it trades with other groups), or it lies
// within two of its own sigmas of the declared value (an estimate too uncertain to refute it). Such a group
// keeps its declared value: replacing it by a noisy estimate would only make the covariance less honest.
bool ConfirmsDeclared(const NoiseGroupEstimate& estimate);

}  // namespace cellcal
