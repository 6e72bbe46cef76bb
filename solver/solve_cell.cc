// A cell's calibration as `cellcal solve` makes it (solver/solve_cell.h).
#include "solver/solve_cell.h"

#include "problems/errors.h"
#include "solver/covariance_scaling.h"

namespace cellcal {
namespace {

// The covariance at the solution, inflated as asked and attached to the result's frames; rank deficiency
// is refused with what is not determined.
CovarianceReport Covariance(const CellSolveOptions& opt,
                            double inflation,
                            std::shared_ptr<NormalEquations> at_answer,
                            SolveResult* r) {
  CovarianceReport cov = ComputeCovariance(*r, opt.covariance_options, std::move(at_answer));
  if (!cov.observable) {
    std::vector<std::string> reasons = {"the problem is rank deficient (nothing written):"};
    reasons.insert(reasons.end(), cov.unobservable.begin(), cov.unobservable.end());
    throw UnsolvableError(reasons);
  }
  InflateCovariance(inflation, &cov);
  AttachFrameCovariances(cov, r);
  return cov;
}

// The cell solved again with every target `scale` times its declared size; its own check gives the scale
// left over (about 1) and its sigma, and the frames' covariance takes the scale's part, J J^T sigma^2 with J
// their change per unit of scale.
CellSolution WithEstimatedScale(const CellProblem& problem, CellSolveOptions opt, double scale) {
  opt.estimate_target_scale = false;
  CellSolution s = SolveCell(CellProblem::Make(WithTargetsScaled(problem.dataset(), scale)), opt);
  TargetScale& t = s.target_scale;
  if (!t.determined || !s.covariance) return s;
  t.scale *= scale, t.sigma *= scale, t.z = 0, t.rejected = false, t.estimated = true;
  t.solved_scale = scale;
  for (BlockCovariance& b : s.covariance->blocks) {
    if (b.per_snapshot) continue;
    const Vector6d j = t.per_unit_scale[b.frame.index()] / scale;  // per unit of the print scale
    b.covariance += j * j.transpose() * t.sigma * t.sigma;
  }
  AttachFrameCovariances(*s.covariance, &s.result);
  return s;
}

}  // namespace

CellSolution SolveCell(std::shared_ptr<const CellProblem> problem, const CellSolveOptions& opt) {
  CellSolution s;
  s.result = SolveBundleAdjustment(problem, opt.solve);
  if (!s.result.usable) throw NotUsableError("the solver found no usable solution: " + s.result.termination);
  // Taken out of the result, whose copies (the cross-validation's folds) must not use them; not held through
  // a cross-validation's solves.
  std::shared_ptr<NormalEquations> at_answer = std::move(s.result.normal_equations);
  if (opt.cross_validation) {
    at_answer.reset();
    s.cross_validation = CrossValidate(s.result, *opt.cross_validation);
  }
  const CrossValidationResult* cv = s.cross_validation ? &*s.cross_validation : nullptr;
  s.covariance_inflation = CovarianceInflation(cv, opt.inflate_covariance);
  if (opt.covariance) {
    s.covariance = Covariance(opt, s.covariance_inflation, at_answer, &s.result);
    s.points = PropagateToPoints(*problem, s.result.poses, *s.covariance, opt.points_in_object);
  }
  if (opt.drop_influence) {
    DropInfluenceOptions drops = *opt.drop_influence;
    drops.threads = opt.solve.threads;
    s.drops = WeighDrops(s.result, drops, at_answer);
  }
  at_answer.reset();  // before the checks below build problems of their own
  if (opt.model_check && s.covariance) {
    ModelCheckOptions check = *opt.model_check;
    check.threads = opt.solve.threads;
    s.model_check = CheckModel(s.result, *s.covariance, check);
  }
  if (opt.target_scale && s.covariance) {
    TargetScaleOptions check = *opt.target_scale;
    check.threads = opt.solve.threads;
    s.target_scale = CheckTargetScale(s.result, *s.covariance, check);
  }
  if (cv && opt.compare_noise_models && s.covariance)
    s.noise_choice = CompareNoiseModels(s.result, *cv, *opt.cross_validation);
  if (opt.estimate_target_scale && s.target_scale.determined)
    return WithEstimatedScale(*problem, opt, s.target_scale.scale);
  s.verdict = AssessSolution(s.result, s.covariance ? &*s.covariance : nullptr, cv, &s.drops, &s.model_check,
                             s.noise_choice ? &*s.noise_choice : nullptr, &s.target_scale);
  return s;
}

}  // namespace cellcal
