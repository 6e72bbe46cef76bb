// Implementation of the joint bundle adjustment (see bundle_adjustment.h): the rounds of solving and outlier
// rejection, and the statistics of the result.
#include "solver/bundle_adjustment.h"

#include <ceres/ceres.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <thread>

#include "problems/errors.h"
#include "solver/gauge.h"
#include "solver/initialize.h"
#include "solver/problem_builder.h"

namespace cellcal {
namespace {

class ProgressLine : public ceres::IterationCallback {
 public:
  explicit ProgressLine(int round) : round_(round) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    std::fprintf(stderr, "round %d  iter %3d  cost %.6e  step %.3e  %.2f s\n", round_, s.iteration, s.cost,
                 s.step_norm, s.cumulative_time_in_seconds);
    return ceres::SOLVER_CONTINUE;
  }

 private:
  int round_;
};

struct Round {
  ceres::Solver::Summary summary;
  long residuals = 0, parameters = 0;
  std::string linear_solver;
};

Round SolveOnce(const CellProblem& cp,
                const SolveOptions& opt,
                ParameterValues* values,
                const std::vector<char>& dropped,
                int round) {
  BuiltProblem built = BuildProblem(cp, opt, values, dropped);
  ceres::Problem& problem = *built.problem;
  ceres::Solver::Options so;
  so.max_num_iterations = opt.max_iterations;
  so.num_threads =
      opt.threads > 0 ? opt.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  so.function_tolerance = opt.function_tolerance;
  so.parameter_tolerance = opt.parameter_tolerance;
  so.gradient_tolerance = opt.gradient_tolerance;
  so.minimizer_progress_to_stdout = false;
  so.logging_type = ceres::SILENT;
  // Eliminate the per-snapshot blocks (flange and board poses) by the Schur complement when they are
  // independent of each other.
  std::vector<double*> e_group;
  for (int i = 0; i < cp.num_frames(); ++i)
    if (built.frame_in_problem[i] && cp.frame(FrameId(i)).per_snapshot())
      e_group.push_back(values->poses[i].data());
  if (!e_group.empty() && !built.shared_elimination) {
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    std::vector<double*> all;
    problem.GetParameterBlocks(&all);
    for (double* b : all) ordering->AddElementToGroup(b, 1);
    for (double* b : e_group) ordering->AddElementToGroup(b, 0);
    so.linear_solver_ordering = ordering;
    so.linear_solver_type = ceres::SPARSE_SCHUR;
  } else {
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  }
  ProgressLine progress(round);
  if (opt.progress) so.callbacks.push_back(&progress);
  Round r;
  ceres::Solve(so, &problem, &r.summary);
  r.residuals = problem.NumResiduals();
  std::vector<double*> all_blocks;
  problem.GetParameterBlocks(&all_blocks);
  for (double* b : all_blocks)
    if (!problem.IsParameterBlockConstant(b)) r.parameters += problem.ParameterBlockTangentSize(b);
  r.linear_solver = ceres::LinearSolverTypeToString(so.linear_solver_type);
  return r;
}

void Accumulate(ResidualStats* s, const Eigen::Vector2d& r) {
  s->points += 1;
  s->rms_px += r.squaredNorm();
}
void Finish(ResidualStats* s) { s->rms_px = s->points ? std::sqrt(s->rms_px / (2.0 * s->points)) : 0.0; }

// Statistics, dropped observations and robot corrections of the final values, labelled for output.
void Describe(const CellProblem& cp, SolveResult* r) {
  const Cell& cell = cp.cell();
  r->frames = cp.ToFrameSet(r->poses);
  const auto errors = ReprojectionErrors(cp, r->poses, r->intrinsics);
  for (int i = 0; i < cp.num_observations(); ++i) {
    const Observation& o = cp.observations()[i];
    const int id = cp.dataset().snapshots[o.snapshot].id;
    if (r->dropped[i]) {
      const double e = errors[i].norm();
      r->dropped_observations.push_back({id, cell.cameras[o.camera].name, cell.targets[o.target].name,
                                         o.point, std::isfinite(e) ? e : -1.0});
      continue;
    }
    Accumulate(&r->per_camera[cell.cameras[o.camera].name], errors[i]);
    Accumulate(&r->per_target[cell.targets[o.target].name], errors[i]);
    Accumulate(&r->per_snapshot[id], errors[i]);
    Accumulate(&r->overall, errors[i]);
  }
  for (auto& [k, s] : r->per_camera) Finish(&s);
  for (auto& [k, s] : r->per_target) Finish(&s);
  for (auto& [k, s] : r->per_snapshot) Finish(&s);
  Finish(&r->overall);
  for (int k = 0; k < cp.num_snapshots(); ++k) {
    const auto flange = cp.FlangeFrame(k);
    if (!flange) continue;
    const Vector6d e = LogPose(cp.frame(*flange).given->Inverse() * r->poses[flange->index()]);
    r->robot_corrections.push_back(
        {cp.dataset().snapshots[k].id, e.tail<3>().norm() * 1e3, RadToDeg(e.head<3>().norm())});
  }
}

}  // namespace

std::string SolveOptions::Check() const {
  if (!(loss_scale > 0) || !std::isfinite(loss_scale))
    return "the robust loss scale must be a positive number";
  if (!(outlier_sigma >= 0) || !std::isfinite(outlier_sigma))
    return "outlier_sigma must be a number >= 0 (0 keeps every observation)";
  if (outlier_sigma > 0 && outlier_sigma < 2) return "outlier_sigma below 2 would drop good observations";
  if (max_rejection_rounds < 0) return "max_rejection_rounds must be >= 0";
  if (max_iterations < 1) return "max_iterations must be >= 1";
  if (threads < 0) return "threads must be >= 0 (0 = all cores)";
  for (int h : held_intrinsics)
    if (h < 0 || h >= 18) return "held_intrinsics entries must be in 0..17";
  return "";
}

SolveResult SolveBundleAdjustment(const Dataset& dataset, const SolveOptions& options) {
  return SolveBundleAdjustment(CellProblem::Make(dataset), options);
}

SolveResult SolveBundleAdjustment(std::shared_ptr<const CellProblem> problem,
                                  const SolveOptions& opt,
                                  const std::vector<Pose>* start) {
  const auto start_time = std::chrono::steady_clock::now();
  if (const std::string e = opt.Check(); !e.empty()) throw InputError("solve options: " + e);
  const CellProblem& cp = *problem;
  if (auto problems = GaugeProblems(cp); !problems.empty()) throw UnsolvableError(problems);
  std::vector<char> dropped(cp.num_observations(), 0);
  SolveResult result;
  result.problem = problem;
  result.options = opt;
  std::vector<Pose> poses;
  if (start) {
    if (static_cast<int>(start->size()) != cp.num_frames())
      throw InputError("solve: the start has " + std::to_string(start->size()) + " poses, the problem " +
                       std::to_string(cp.num_frames()) + " frames");
    poses = *start;
    result.initialization_log.push_back("started from the given values");
  } else {
    const Initialization init = Initialize(cp, dropped);
    if (!init.undetermined.empty()) throw UnsolvableError(init.undetermined);
    poses = init.Poses();
    result.initialization_log.push_back(init.log);
  }
  ParameterValues values(poses, DeclaredIntrinsics(cp.cell()));
  // With outlier rejection: a first solve under a Cauchy loss (scale 2 sigma per point) that outliers cannot
  // drag far, then rounds that keep exactly the points within k sigma of the current estimate (a point
  // dropped early comes back if it fits later) until the kept set stops changing.
  const bool reject = opt.outlier_sigma > 0;
  const bool robust_first = reject && opt.loss == SolveOptions::Loss::kNone;
  for (int round = 0;; ++round) {
    SolveOptions this_round = opt;
    if (round == 0 && robust_first) {
      this_round.loss = SolveOptions::Loss::kCauchy;
      this_round.loss_scale = 2.0;
      this_round.loss_scale_unit = SolveOptions::LossScaleUnit::kSigmas;
      // It only has to find which points fit; the plain rounds after it converge tightly.
      this_round.function_tolerance = std::max(opt.function_tolerance, 1e-6);
      this_round.parameter_tolerance = std::max(opt.parameter_tolerance, 1e-6);
    }
    const Round r = SolveOnce(cp, this_round, &values, dropped, round);
    if (round == 0) result.initial_cost = r.summary.initial_cost;
    result.final_cost = r.summary.final_cost;
    result.iterations += static_cast<int>(r.summary.iterations.size());
    result.termination = r.summary.message;
    result.usable = r.summary.IsSolutionUsable();
    result.num_residuals = r.residuals;
    result.num_parameters = r.parameters;
    result.linear_solver = r.linear_solver;
    result.rounds = round + 1;
    if (!result.usable || !reject || round > opt.max_rejection_rounds) break;
    const auto errors = ReprojectionErrors(cp, values.Poses(), values.Intrinsics(cp.cell()));
    std::vector<char> next(cp.num_observations(), 0);
    for (int i = 0; i < cp.num_observations(); ++i) {
      const double e = errors[i].norm();
      next[i] = !std::isfinite(e) ||
                e / cp.cell().cameras[cp.observations()[i].camera].pixel_noise_px > opt.outlier_sigma;
    }
    // Stop once a plain (non-robust) round has run on the set it keeps.
    if (next == dropped && !(round == 0 && robust_first)) break;
    dropped = next;
  }
  result.dropped = dropped;
  result.poses = values.Poses();
  result.intrinsics = values.Intrinsics(cp.cell());
  result.intrinsics_refined = opt.refine_intrinsics;
  if (result.num_residuals > result.num_parameters)
    result.sigma0 = std::sqrt(2.0 * result.final_cost / (result.num_residuals - result.num_parameters));
  Describe(cp, &result);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return result;
}

}  // namespace cellcal
