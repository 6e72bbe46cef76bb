// The bookkeeping of a solve's state (see solve_state.h): its options for plain and robust rounds, the rounds
// and the phase times.
#include "solver/solve_state.h"

#include <algorithm>

namespace cellcal {

SolveState::SolveState(std::shared_ptr<const CellProblem> p,
                       const SolveOptions& opt,
                       const std::vector<Pose>* s)
    : problem_ptr(std::move(p)),
      problem(*problem_ptr),
      options(opt),
      start(s),
      estimate(opt.noise == SolveOptions::Noise::kEstimate),
      reject(opt.outlier_sigma > 0),
      plain(opt),
      robust(opt),
      dropped(problem.num_observations(), 0),
      start_time_(std::chrono::steady_clock::now()),
      last_mark_(start_time_) {
  robust.loss = SolveOptions::Loss::kCauchy;
  robust.loss_scale = opt.robust_start.cauchy_scale_sigmas;
  robust.loss_scale_unit = SolveOptions::LossScaleUnit::kSigmas;
  robust.function_tolerance = std::max(opt.function_tolerance, opt.robust_start.tolerance);
  robust.parameter_tolerance = std::max(opt.parameter_tolerance, opt.robust_start.tolerance);
  result.problem = problem_ptr;
  result.options = opt;
  result.usable = true;  // until a solve says otherwise
}

void SolveState::Mark(const std::string& name) {
  result.phase_seconds.emplace_back(name, SecondsSince(last_mark_));
  last_mark_ = std::chrono::steady_clock::now();
}

void SolveState::Record(const Round& r, int number, const char* kind, const char* before) {
  const double other = SecondsSince(last_mark_) - r.build_seconds - r.solve_seconds;
  if (other > 1e-3) result.phase_seconds.emplace_back(before, other);
  const std::string name = "round " + std::to_string(number) + " (" + kind + ")";
  result.phase_seconds.emplace_back(name + " build", r.build_seconds);
  result.phase_seconds.emplace_back(name + " solve", r.solve_seconds);
  last_mark_ = std::chrono::steady_clock::now();
  if (number == 0) result.initial_cost = r.summary.initial_cost;
  result.final_cost = r.summary.final_cost;
  result.iterations += static_cast<int>(r.summary.iterations.size());
  result.termination = r.summary.message;
  result.usable = r.summary.IsSolutionUsable();
  result.num_residuals = r.residuals;
  result.num_parameters = r.parameters;
  result.linear_solver = r.linear_solver;
  result.rounds = number + 1;
}

void SolveState::Solve(
    const SolveOptions& o, const NoiseModel& n, const char* kind, const char* before, ParameterTable* on) {
  kept_normal.reset();
  Record(SolveOnce(problem, o, n, on ? on : &values, dropped, round), round, kind, before);
  ++round;
}

InitOptions SolveState::InitOptionsOfSolve() const {
  InitOptions o;
  o.threads = options.threads;
  return o;
}

}  // namespace cellcal
