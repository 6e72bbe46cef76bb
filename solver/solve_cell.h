// A cell's calibration as `cellcal solve` makes it: the joint bundle adjustment, then (as asked) the held-out
// cross-validation, the covariance of every estimated frame (inflated by the cross-validation's calibration
// factor when asked), its propagation to points, the weight of what was dropped, the check of the held
// intrinsics against refining them, and the verdict on the whole. One call, so that every
// caller gets the stages in the same order on the same problem.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "solver/bundle_adjustment.h"
#include "solver/covariance.h"
#include "solver/cross_validation.h"
#include "solver/drop_influence.h"
#include "solver/held_out_choice.h"
#include "solver/model_check.h"
#include "solver/target_scale.h"
#include "solver/verdict.h"

namespace cellcal {

struct CellSolveOptions {
  SolveOptions solve;
  bool covariance = true;  // compute the covariance and propagate it to points
  CovarianceOptions covariance_options;
  std::optional<CrossValidationOptions> cross_validation;  // none: not run
  // Scale the covariance by the square of the cross-validation's calibration factor when it is above 1
  // (solver/covariance_scaling.h); needs `cross_validation`.
  bool inflate_covariance = false;
  std::vector<Eigen::Vector3d> points_in_object;  // metres, in each object's frame: reported in world
  // Weigh what was dropped as outliers (solver/drop_influence.h); none: not weighed.
  std::optional<DropInfluenceOptions> drop_influence = DropInfluenceOptions();
  // Check the held intrinsics against refining them (solver/model_check.h); none: not checked. Needs
  // `covariance`.
  std::optional<ModelCheckOptions> model_check = ModelCheckOptions();
  // Check the targets' declared sizes against the robot's translations (solver/target_scale.h); none: not
  // checked. Needs `covariance`.
  std::optional<TargetScaleOptions> target_scale = TargetScaleOptions();
  // Solve again with every target at the print scale the check found (when the data determine it), the
  // frames' covariance widened by the scale's sigma.
  bool estimate_target_scale = false;
  // With `cross_validation` and the noise learned: the noise as declared solved and cross-validated too
  // (solver/held_out_choice.h).
  bool compare_noise_models = true;
};

struct CellSolution {
  SolveResult result;  // its frames carry their covariance when it was computed
  std::optional<CovarianceReport> covariance;
  std::vector<PointUncertainty> points;  // with the covariance
  std::optional<CrossValidationResult> cross_validation;
  double covariance_inflation = 1.0;  // the factor the sigmas were scaled by
  DropInfluence drops;                // the weight of what was dropped (not weighed: drops.weighed false)
  ModelCheck model_check;             // not run: model_check.run false, with its note
  TargetScale target_scale;           // not run: target_scale.run false, with its note
  std::optional<HeldOutCandidate> noise_choice;  // the noise as declared, judged by held-out prediction
  Verdict verdict;
};

// Throws UnsolvableError (as posed, or rank deficient at the solution: nothing to report), NotUsableError
// (the solver found no usable solution) and InputError (options).
CellSolution SolveCell(std::shared_ptr<const CellProblem> problem, const CellSolveOptions& options);

}  // namespace cellcal
