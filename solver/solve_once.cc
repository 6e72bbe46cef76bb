// Implementation of one solve of the joint problem (see solve_once.h).
#include "solver/solve_once.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <memory>
#include <thread>

#include "solver/problem_builder.h"

namespace cellcal {
namespace {

// One line per solver iteration, to the options' progress callback.
// Progress that fits the run: an iteration line only once a second (a 0.2 s solve prints none), and a line
// when the solve ends.
class ProgressLine : public ceres::IterationCallback {
 public:
  ProgressLine(int round, const std::function<void(const std::string&)>& line)
      : name_(round == kTrialSolve ? std::string("trial solve") : "round " + std::to_string(round)),
        line_(line) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (s.cumulative_time_in_seconds >= next_s_) {
      next_s_ = s.cumulative_time_in_seconds + 1.0;
      if (s.iteration > 0) Print("iter " + std::to_string(s.iteration), s.cost, s.cumulative_time_in_seconds);
    }
    return ceres::SOLVER_CONTINUE;
  }
  void Done(const ceres::Solver::Summary& s) const {
    Print(std::to_string(s.iterations.size() > 0 ? s.iterations.size() - 1 : 0) + " iterations, done",
          s.final_cost, s.total_time_in_seconds);
  }

 private:
  void Print(const std::string& what, double cost, double seconds) const {
    char text[200];
    std::snprintf(text, sizeof(text), "%s  %s  cost %.6e  %.2f s", name_.c_str(), what.c_str(), cost,
                  seconds);
    line_(text);
  }
  std::string name_;
  const std::function<void(const std::string&)>& line_;
  double next_s_ = 1.0;
};

}  // namespace

double SecondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

namespace {
constexpr int kDenseSchurMaxColumns = 200;
}  // namespace

Round SolveOnce(const CellProblem& cp,
                const SolveOptions& opt,
                const NoiseModel& noise,
                ParameterTable* values,
                const std::vector<char>& dropped,
                int round) {
  const auto build_start = std::chrono::steady_clock::now();
  BuiltProblem built = BuildProblem(cp, opt, noise, values, dropped, BuildPurpose::kSolve);
  const double build_seconds = SecondsSince(build_start);
  ceres::Problem& problem = *built.problem;
  ceres::Solver::Options so;
  const bool reference = opt.formulation == SolveOptions::Formulation::kReference;
  so.max_num_iterations = opt.max_iterations;
  so.num_threads =
      opt.threads > 0 ? opt.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  so.function_tolerance = opt.function_tolerance;
  so.parameter_tolerance = opt.parameter_tolerance;
  so.gradient_tolerance = opt.gradient_tolerance;
  so.minimizer_progress_to_stdout = false;
  so.logging_type = ceres::SILENT;
  // Eliminate the per-snapshot blocks (flange and board poses) by the Schur complement when they are
  // independent of each other. With every shared block held (only the snapshots' own poses free), the normal
  // equations are block diagonal already: Ceres' Schur solvers would fall back to a dense factorisation.
  std::vector<double*> e_group;
  bool shared_free = false;  // a free block every snapshot shares: what the Schur complement reduces to
  int shared_columns = 0;    // its tangent dimensions
  for (int i = 0; i < values->size(); ++i) {
    if (!built.in_problem[i]) continue;
    if (values->block(i).snapshot >= 0) {
      e_group.push_back(values->data(i));
    } else if (!values->block(i).constant) {
      shared_free = true;
      shared_columns += problem.ParameterBlockTangentSize(values->data(i));
    }
  }
  if (reference) {
    // Ceres' defaults (SPARSE_NORMAL_CHOLESKY with SuiteSparse, one thread) but the tolerances.
    so.num_threads = 1;
  } else if (!e_group.empty() && !built.shared_elimination && shared_free) {
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    std::vector<double*> all;
    problem.GetParameterBlocks(&all);
    for (double* b : all) ordering->AddElementToGroup(b, 1);
    for (double* b : e_group) ordering->AddElementToGroup(b, 0);
    so.linear_solver_ordering = ordering;
    // A small reduced system is factored densely: SuiteSparse's symbolic analysis in every solve costs more
    // than the factorisation (the paper cell's 66 columns: 3 % of its process).
    so.linear_solver_type =
        shared_columns <= kDenseSchurMaxColumns ? ceres::DENSE_SCHUR : ceres::SPARSE_SCHUR;
  } else {
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  }
  ProgressLine progress(round, opt.progress_line);
  if (opt.progress && opt.progress_line) so.callbacks.push_back(&progress);
  Round r;
  r.build_seconds = build_seconds;
  const auto solve_start = std::chrono::steady_clock::now();
  ceres::Solve(so, &problem, &r.summary);
  r.solve_seconds = SecondsSince(solve_start);
  if (opt.progress && opt.progress_line) progress.Done(r.summary);
  VLOG(2) << r.summary.FullReport();
  // The measurements' rows (a robust view's block holds a third, zero row per point for its model).
  for (const BlockRows& rows : built.rows) r.residuals += static_cast<long>(rows.group.size());
  std::vector<double*> all_blocks;
  problem.GetParameterBlocks(&all_blocks);
  for (double* b : all_blocks)
    if (!problem.IsParameterBlockConstant(b)) r.parameters += problem.ParameterBlockTangentSize(b);
  r.linear_solver = ceres::LinearSolverTypeToString(so.linear_solver_type);
  return r;
}

}  // namespace cellcal
