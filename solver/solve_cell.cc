// A cell's calibration as `cellcal solve` makes it (solver/solve_cell.h).
#include "solver/solve_cell.h"

#include "problems/errors.h"
#include "solver/covariance_scaling.h"

namespace cellcal {
namespace {

// The covariance at the solution, inflated as asked and attached to the result's frames; rank deficiency
// is refused with what is not determined.
CovarianceReport Covariance(const CellSolveOptions& opt, double inflation, SolveResult* r) {
  CovarianceReport cov = ComputeCovariance(*r, opt.covariance_options);
  if (!cov.observable) {
    std::vector<std::string> reasons = {"the problem is rank deficient (nothing written):"};
    reasons.insert(reasons.end(), cov.unobservable.begin(), cov.unobservable.end());
    throw UnsolvableError(reasons);
  }
  InflateCovariance(inflation, &cov);
  AttachFrameCovariances(cov, r);
  return cov;
}

}  // namespace

CellSolution SolveCell(std::shared_ptr<const CellProblem> problem, const CellSolveOptions& opt) {
  CellSolution s;
  s.result = SolveBundleAdjustment(problem, opt.solve);
  if (!s.result.usable) throw NotUsableError("the solver found no usable solution: " + s.result.termination);
  if (opt.cross_validation) s.cross_validation = CrossValidate(s.result, *opt.cross_validation);
  const CrossValidationResult* cv = s.cross_validation ? &*s.cross_validation : nullptr;
  s.covariance_inflation = CovarianceInflation(cv, opt.inflate_covariance);
  if (opt.covariance) {
    s.covariance = Covariance(opt, s.covariance_inflation, &s.result);
    s.points = PropagateToPoints(*problem, s.result.poses, *s.covariance, opt.points_in_object);
  }
  if (opt.drop_influence) {
    DropInfluenceOptions drops = *opt.drop_influence;
    drops.threads = opt.solve.threads;
    s.drops = WeighDrops(s.result, drops);
  }
  if (opt.model_check && s.covariance) {
    ModelCheckOptions check = *opt.model_check;
    check.threads = opt.solve.threads;
    s.model_check = CheckModel(s.result, *s.covariance, check);
  }
  if (cv && opt.compare_noise_models && s.covariance)
    s.noise_choice = CompareNoiseModels(s.result, *cv, *opt.cross_validation);
  s.verdict = AssessSolution(s.result, s.covariance ? &*s.covariance : nullptr, cv, &s.drops, &s.model_check,
                             s.noise_choice ? &*s.noise_choice : nullptr);
  return s;
}

}  // namespace cellcal
