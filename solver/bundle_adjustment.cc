// Implementation of the joint bundle adjustment (see bundle_adjustment.h).
#include "solver/bundle_adjustment.h"

#include <ceres/ceres.h>
#include <ceres/manifold.h>
#include <ceres/product_manifold.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <set>
#include <thread>

#include "problems/pose_block.h"
#include "problems/residuals.h"
#include "solver/frame_poses.h"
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

FrameSet ToFrameSet(const std::vector<FrameInfo>& infos, const std::map<std::string, PoseBlock>& blocks) {
  FrameSet fs;
  for (const FrameInfo& f : infos)
    fs.frames.push_back({f.name, f.kind, f.parent, FromBlock(blocks.at(f.name).data())});
  return fs;
}

struct Round {
  ceres::Solver::Summary summary;
  long residuals = 0, parameters = 0;
  std::string linear_solver;
};

Round SolveOnce(const Dataset& d,
                const SolveOptions& opt,
                const std::vector<FrameInfo>& infos,
                std::map<std::string, PoseBlock>* blocks,
                std::vector<IntrinsicsBlock>* intrinsics,
                const std::vector<bool>& dropped,
                int round) {
  BuiltProblem built = BuildProblem(d, opt, infos, blocks, intrinsics, dropped);
  ceres::Problem& problem = *built.problem;
  const std::set<double*>& per_snapshot_blocks = built.per_snapshot_blocks;
  const bool shared_elimination = built.shared_elimination;
  ceres::Solver::Options so;
  so.max_num_iterations = opt.max_iterations;
  so.num_threads = opt.threads > 0 ? opt.threads : std::max(1u, std::thread::hardware_concurrency());
  so.function_tolerance = opt.function_tolerance;
  so.parameter_tolerance = opt.parameter_tolerance;
  so.gradient_tolerance = opt.gradient_tolerance;
  so.minimizer_progress_to_stdout = false;
  so.logging_type = ceres::SILENT;
  // Eliminate the per-snapshot blocks (flange and board poses) by the Schur complement when they are
  // independent.
  std::vector<double*> e_group;
  for (const double* b : per_snapshot_blocks)
    if (problem.NumResidualBlocks() > 0 && !problem.IsParameterBlockConstant(const_cast<double*>(b)))
      e_group.push_back(const_cast<double*>(b));
  if (!e_group.empty() && !shared_elimination) {
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    std::vector<double*> all;
    problem.GetParameterBlocks(&all);
    const std::set<double*> e(e_group.begin(), e_group.end());
    for (double* b : all) ordering->AddElementToGroup(b, e.count(b) ? 0 : 1);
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
  r.parameters = 0;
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

}  // namespace

std::string SolveOptions::Check() const {
  if (!(loss_scale_px > 0)) return "loss_scale_px must be positive";
  if (!(outlier_sigma >= 0)) return "outlier_sigma must be >= 0 (0 keeps every observation)";
  if (outlier_sigma > 0 && outlier_sigma < 2) return "outlier_sigma below 2 would drop good observations";
  if (max_rejection_rounds < 0) return "max_rejection_rounds must be >= 0";
  if (max_iterations < 1) return "max_iterations must be >= 1";
  if (threads < 0) return "threads must be >= 0";
  return "";
}

SolveResult SolveBundleAdjustment(const Dataset& d, const SolveOptions& opt) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string e = opt.Check(); !e.empty()) throw std::invalid_argument(e);
  if (auto problems = GaugeProblems(d); !problems.empty()) throw UnsolvableError(problems);
  std::vector<bool> dropped(d.observations.size(), false);
  const Initialization init = Initialize(d, dropped);
  if (!init.undetermined.empty()) throw UnsolvableError(init.undetermined);
  const std::vector<FrameInfo> infos = UnknownFrames(d);
  std::map<std::string, PoseBlock> blocks;
  for (const FrameInfo& f : infos) blocks[f.name] = ToBlock(init.poses.at(f.name));

  std::vector<IntrinsicsBlock> intrinsics;
  for (const Camera& c : d.cell.cameras) intrinsics.push_back(ToIntrinsicsBlock(c.intrinsics));
  // Reprojection under the current intrinsics (refined ones when refining).
  auto current_dataset = [&]() {
    Dataset copy = d;
    for (size_t c = 0; c < copy.cell.cameras.size(); ++c)
      copy.cell.cameras[c].intrinsics = FromIntrinsicsBlock(intrinsics[c], copy.cell.cameras[c].intrinsics);
    return copy;
  };
  SolveResult result;
  result.initialization_log = init.log;
  // With outlier rejection: a first solve under a Cauchy loss (scale 2 sigma per point) that outliers cannot
  // drag far, then rounds that keep exactly the points within k sigma of the current estimate (a point
  // dropped early comes back if it fits later) until the kept set stops changing.
  const bool reject = opt.outlier_sigma > 0;
  SolveOptions first = opt;
  if (reject && opt.loss == SolveOptions::Loss::kNone) {
    first.loss = SolveOptions::Loss::kCauchy;
    first.loss_scale_px = 2.0;  // in units of each camera's sigma, see below
  }
  for (int round = 0;; ++round) {
    SolveOptions this_round = round == 0 ? first : opt;
    if (round == 0 && reject && opt.loss == SolveOptions::Loss::kNone) {
      this_round.loss_scale_px = -2.0;  // 2 sigma, see SolveOnce
      // It only has to find which points fit; the plain rounds after it converge tightly.
      this_round.function_tolerance = std::max(opt.function_tolerance, 1e-6);
      this_round.parameter_tolerance = std::max(opt.parameter_tolerance, 1e-6);
    }
    const Round r = SolveOnce(d, this_round, infos, &blocks, &intrinsics, dropped, round);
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
    const FrameSet fs = ToFrameSet(infos, blocks);
    const Dataset now = opt.refine_intrinsics ? current_dataset() : Dataset();  // copies only when refining
    const Dataset& dd = opt.refine_intrinsics ? now : d;
    const auto res = ReprojectionResiduals(dd, FramePoses(dd, fs));
    std::vector<bool> next(d.observations.size(), false);
    for (size_t i = 0; i < res.size(); ++i) {
      const double e = res[i].norm();
      next[i] = !std::isfinite(e) ||
                e / d.cell.cameras[d.observations[i].camera].pixel_noise_px > opt.outlier_sigma;
    }
    // Stop once a plain (non-robust) round has run on the set it keeps.
    const bool robust_round = round == 0 && this_round.loss != opt.loss;
    if (next == dropped && !robust_round) break;
    dropped = next;
  }
  result.dropped_mask = dropped;
  const Dataset refined_copy = opt.refine_intrinsics ? current_dataset() : Dataset();
  const Dataset& refined = opt.refine_intrinsics ? refined_copy : d;
  for (const Camera& c : refined.cell.cameras) result.intrinsics[c.name] = c.intrinsics;
  result.intrinsics_refined = opt.refine_intrinsics;
  {
    const FrameSet fs = ToFrameSet(infos, blocks);
    const auto res = ReprojectionResiduals(refined, FramePoses(refined, fs));
    for (size_t i = 0; i < res.size(); ++i)
      if (dropped[i]) {
        const Observation& o = d.observations[i];
        const double e = res[i].norm();
        result.dropped.push_back({d.snapshots[o.snapshot].id, d.cell.cameras[o.camera].name,
                                  d.cell.targets[o.target].name, o.point, std::isfinite(e) ? e : -1.0});
      }
  }
  result.frames = ToFrameSet(infos, blocks);
  if (result.num_residuals > result.num_parameters)
    result.sigma0 = std::sqrt(2.0 * result.final_cost / (result.num_residuals - result.num_parameters));
  // Statistics over the observations kept.
  const auto res = ReprojectionResiduals(refined, FramePoses(refined, result.frames));
  for (size_t i = 0; i < res.size(); ++i) {
    if (dropped[i]) continue;
    const Observation& o = d.observations[i];
    Accumulate(&result.per_camera[d.cell.cameras[o.camera].name], res[i]);
    Accumulate(&result.per_target[d.cell.targets[o.target].name], res[i]);
    Accumulate(&result.per_snapshot[d.snapshots[o.snapshot].id], res[i]);
    Accumulate(&result.overall, res[i]);
  }
  for (auto& [k, s] : result.per_camera) Finish(&s);
  for (auto& [k, s] : result.per_target) Finish(&s);
  for (auto& [k, s] : result.per_snapshot) Finish(&s);
  Finish(&result.overall);
  if (d.cell.robot.present)
    for (const Snapshot& s : d.snapshots) {
      const Pose est = FromBlock(blocks.at(FlangeFrameName(s.id)).data());
      const Vector6d e = LogPose(s.measured_world_from_flange->Inverse() * est);
      result.robot_corrections.push_back({s.id, e.tail<3>().norm() * 1e3, RadToDeg(e.head<3>().norm())});
    }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace cellcal
