// The model chosen by held-out prediction, where the solve has it to hand: with `--cross_validate` and the
// noise learned, the same cell solved with the noise as declared (the exact-robot reading a datasheet gives)
// and cross-validated on the same folds. Its held-out log score against the solution's (the predicted
// density at every held-out pixel: small errors and honest sigmas both count; the raw prediction error alone
// favours a model that trusts the robot, since it is fitted to the very criterion of prediction through the
// robot) says which model predicts snapshots the solve did not see, and the shift between the two answers, in
// the solution's sigmas, is how far the answer depends on the noise model. docs/solver.md §7.9.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "solver/cross_validation.h"
#include "solver/model_check.h"

namespace cellcal {

struct HeldOutCandidate {
  std::string model;  // "the noise as declared"
  CrossValidationResult cross_validation;
  FrameShift largest_shift;  // of a static frame, from the solution's answer, in the solution's sigmas
  // Its held-out log score (CrossValidationResult::log_score) is below the solution's by more than
  // kPredictionMargin nats per point ...
  bool predicts_better = false;
  // ... or within it either way: the two predict about as well.
  bool predicts_as_well = false;
};

// A tenth of a nat per point: a predicted density 10 % higher at every held-out pixel.
constexpr double kPredictionMargin = 0.1;

// None when the comparison does not apply (the noise not learned, no learned group used, the candidate not
// solvable or not predictable). `solution` must carry its frames' covariance.
std::optional<HeldOutCandidate> CompareNoiseModels(const SolveResult& solution,
                                                   const CrossValidationResult& solution_cv,
                                                   const CrossValidationOptions& options);

}  // namespace cellcal
