// The joint bundle adjustment (see bundle_adjustment.h): the stages of solve_stages.h in their order, and a
// refit of a solution without some of its observations.
#include "solver/bundle_adjustment.h"

#include <ceres/ceres.h>

#include <cmath>

#include "problems/errors.h"
#include "solver/families/families.h"
#include "solver/problem_builder.h"
#include "solver/solve_once.h"
#include "solver/solve_stages.h"

namespace cellcal {

SolveResult SolveBundleAdjustment(const Dataset& dataset, const SolveOptions& options) {
  return SolveBundleAdjustment(CellProblem::Make(dataset), options);
}

namespace {

// The second stage of a staged kinematic solve: the dataset with every camera and every observed target held
// at the first stage's answer.
Dataset HeldAtFirstStage(const CellProblem& cp, const SolveResult& first) {
  Dataset d = cp.dataset();
  for (int c = 0; c < cp.num_cameras(); ++c) {
    d.cell.cameras[c].mount_from_camera = first.poses[cp.CameraFrame(c).index()];
    d.cell.cameras[c].fixed = true;
  }
  for (int t = 0; t < cp.num_targets(); ++t)
    if (const auto frame = cp.TargetFrame(t)) {
      d.cell.targets[t].mount_from_target = first.poses[frame->index()];
      d.cell.targets[t].prior = OffsetPrior::kFixed;
    }
  return d;
}

}  // namespace

SolveResult SolveBundleAdjustment(std::shared_ptr<const CellProblem> problem,
                                  const SolveOptions& options,
                                  const std::vector<Pose>* start) {
  if (options.kinematics_stages == SolveOptions::KinematicsStages::kStaged &&
      UsesKinematics(*problem, options)) {
    SolveOptions first = options, second = options;
    first.kinematics = SolveOptions::Kinematics::kOff;
    second.kinematics = SolveOptions::Kinematics::kOn;
    second.kinematics_stages = SolveOptions::KinematicsStages::kJoint;
    SolveResult cell = SolveBundleAdjustment(problem, first, start);
    if (!cell.usable) return cell;
    return SolveBundleAdjustment(CellProblem::Make(HeldAtFirstStage(*problem, cell)), second);
  }
  if (options.noise == SolveOptions::Noise::kDeclared)
    for (const Camera& c : problem->cell().cameras)
      if (c.pixel_noise_learned)
        throw InputError("cameras: " + c.name +
                         ": pixel_noise_px: learn declares no noise, and --noise=declared "
                         "uses the declared noise: declare a value in px, or let the noise be learned "
                         "(--noise=estimate, the default)");
  SolveState state(std::move(problem), options, start);
  CheckSolvable(&state);
  ChooseLearningSubset(&state);
  Start(&state);
  CheckObservability(&state);
  RobustPass(&state);
  SettleNoiseAndOutliers(&state);
  ModelSharedErrors(&state);
  FinishOnEverySnapshot(&state);
  Finish(&state);
  return std::move(state.result);
}

SolveResult RefitWithout(const SolveResult& full, const std::vector<char>& dropped) {
  const CellProblem& cp = *full.problem;
  SolveResult r;
  r.problem = full.problem;
  r.options = full.options;
  r.noise = full.noise;
  r.noise_estimates = full.noise_estimates;
  r.dropped = dropped;
  r.intrinsics_refined = full.intrinsics_refined;
  ParameterTable values = RegisterUnknowns(cp, full.options, full.poses, full.intrinsics, &full.parameters);
  SolveOptions plain = full.options;
  plain.loss = SolveOptions::Loss::kNone;
  plain.progress = false;
  const Round round = SolveOnce(cp, plain, full.noise, &values, dropped, 0);
  r.usable = round.summary.IsSolutionUsable();
  r.termination = round.summary.message;
  r.initial_cost = round.summary.initial_cost;
  r.final_cost = round.summary.final_cost;
  r.iterations = static_cast<int>(round.summary.iterations.size());
  r.rounds = 1;
  r.num_residuals = round.residuals;
  r.num_parameters = round.parameters;
  r.linear_solver = round.linear_solver;
  if (r.num_residuals > r.num_parameters)
    r.sigma0 = std::sqrt(2.0 * r.final_cost / (r.num_residuals - r.num_parameters));
  r.poses = values.Poses();
  r.intrinsics = values.Intrinsics(full.intrinsics);
  r.parameters = std::move(values);
  return r;
}

}  // namespace cellcal
