// Where the time of a calibration goes, per simulated case (io/bench_case.h).
#include "io/bench_case.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "io/dataset_io.h"
#include "problems/errors.h"
#include "problems/simulation/simulator.h"
#include "solver/bundle_adjustment.h"
#include "solver/covariance.h"
#include "solver/initialize.h"
#include "solver/problem_builder.h"

namespace cellcal {
namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

double PeakMegabytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // kB on Linux
}

// The median seconds of `repetitions` runs of `step`.
template <typename Step>
double MedianSeconds(int repetitions, const Step& step) {
  std::vector<double> times;
  for (int rep = 0; rep < repetitions; ++rep) {
    const auto t = Clock::now();
    step();
    times.push_back(Since(t));
  }
  return Median(times);
}

// One residual + Jacobian evaluation of every reprojection block.
void EvaluateOnce(const BuiltProblem& built) {
  std::vector<double> residuals, jacobian_storage;
  for (size_t i = 0; i < built.blocks.size(); ++i) {
    if (built.rows[i].points.empty()) continue;  // priors
    const ceres::CostFunction* cost = built.problem->GetCostFunctionForResidualBlock(built.blocks[i]);
    std::vector<double*> params;
    built.problem->GetParameterBlocksForResidualBlock(built.blocks[i], &params);
    residuals.resize(cost->num_residuals());
    size_t total = 0;
    for (int32_t size : cost->parameter_block_sizes()) total += static_cast<size_t>(size);
    jacobian_storage.resize(total * cost->num_residuals());
    std::vector<double*> jacobians;
    size_t offset = 0;
    for (int32_t size : cost->parameter_block_sizes()) {
      jacobians.push_back(jacobian_storage.data() + offset);
      offset += static_cast<size_t>(size) * cost->num_residuals();
    }
    cost->Evaluate(params.data(), residuals.data(), jacobians.data());
  }
}

// Seconds of one evaluation of every reprojection block, one thread (the median of `repetitions`).
double EvaluationSeconds(const CellProblem& cp,
                         const SolveOptions& opt,
                         const std::vector<Pose>& poses,
                         int repetitions) {
  ParameterTable values = RegisterUnknowns(cp, opt, poses, DeclaredIntrinsics(cp.cell()));
  const NoiseModel noise = NoiseModel::Declared(cp.cell());
  BuiltProblem built = BuildProblem(cp, opt, noise, &values, std::vector<char>(cp.num_observations(), 0),
                                    BuildPurpose::kSolve);
  return MedianSeconds(repetitions, [&] { EvaluateOnce(built); });
}

double PhaseTotal(const SolveResult& r, const std::string& contains) {
  double total = 0;
  for (const auto& [name, seconds] : r.phase_seconds)
    if (name.find(contains) != std::string::npos) total += seconds;
  return total;
}

// The largest difference between two results' frames, in units of the first's sigmas (per axis).
double LargestDifferenceInSigmas(const SolveResult& a, const SolveResult& b, const CovarianceReport& cov) {
  double worst = 0;
  for (const BlockCovariance& block : cov.blocks) {
    const int f = block.frame.index();
    const Vector6d d = LogPose(a.poses[f].Inverse() * b.poses[f]);
    for (int i = 0; i < 6; ++i) {
      const double sigma = std::sqrt(block.covariance(i, i));
      if (sigma > 0) worst = std::max(worst, std::abs(d[i]) / sigma);
    }
  }
  return worst;
}

// One residual + Jacobian evaluation per corner, both formulations.
void BenchEvaluation(const CellProblem& cp,
                     const std::vector<Pose>& start,
                     int reps,
                     int setup_reps,
                     const BenchOptions& opt,
                     nlohmann::json* j) {
  SolveOptions fast, reference;
  reference.formulation = SolveOptions::Formulation::kReference;
  const double corners = static_cast<double>(cp.num_observations());
  const double eval_fast = EvaluationSeconds(cp, fast, start, reps);
  (*j)["evaluate"]["fast_ns_per_corner"] = 1e9 * eval_fast / corners;
  if (!opt.reference) return;
  const double eval_reference = EvaluationSeconds(cp, reference, start, setup_reps);
  (*j)["evaluate"]["reference_ns_per_corner"] = 1e9 * eval_reference / corners;
  (*j)["evaluate"]["ratio"] = eval_reference / eval_fast;
}

// One plain solve (declared noise, no loss, no rejection) from the same start, both formulations.
void BenchPlainSolve(const std::shared_ptr<const CellProblem>& cp,
                     const std::vector<Pose>& start,
                     const BenchOptions& opt,
                     nlohmann::json* j) {
  auto plain = [&](SolveOptions s) {
    s.noise = SolveOptions::Noise::kDeclared;
    s.outlier_sigma = 0;
    s.check_conventions = false;
    s.threads = opt.threads;
    return SolveBundleAdjustment(cp, s, &start);
  };
  nlohmann::json& p = (*j)["plain_solve"];
  const SolveResult fast = plain(SolveOptions());
  p["fast_seconds"] = PhaseTotal(fast, "round");
  p["fast_iterations"] = fast.iterations;
  p["linear_solver"] = fast.linear_solver;
  (*j)["peak_mb_after_plain_solve"] = PeakMegabytes();
  if (!opt.reference) return;
  SolveOptions reference_options;
  reference_options.formulation = SolveOptions::Formulation::kReference;
  const SolveResult reference = plain(reference_options);
  p["reference_seconds"] = PhaseTotal(reference, "round");
  p["reference_iterations"] = reference.iterations;
  p["reference_linear_solver"] = reference.linear_solver;
  p["ratio"] = PhaseTotal(reference, "round") / PhaseTotal(fast, "round");
  const CovarianceReport cov = ComputeCovariance(fast, CovarianceOptions());
  if (cov.observable) p["largest_difference_sigmas"] = LargestDifferenceInSigmas(fast, reference, cov);
}

// The whole solve as `cellcal solve` runs it (from no guess, noise estimated, outliers rejected), and the
// covariance, `reps` times.
void BenchFullSolve(const std::shared_ptr<const CellProblem>& cp, int reps, int threads, nlohmann::json* j) {
  std::vector<double> solve_times, covariance_times, total_times;
  SolveResult full;
  for (int rep = 0; rep < reps; ++rep) {
    SolveOptions opt;
    opt.threads = threads;
    const auto t = Clock::now();
    full = SolveBundleAdjustment(cp, opt);
    solve_times.push_back(Since(t));
    const auto tc = Clock::now();
    const CovarianceReport cov =
        ComputeCovariance(full, CovarianceOptions(), std::move(full.normal_equations));
    covariance_times.push_back(Since(tc));
    total_times.push_back(Since(t));
  }
  nlohmann::json& s = (*j)["solve"];
  s["seconds"] = Median(solve_times);
  s["covariance_seconds"] = Median(covariance_times);
  s["solve_and_covariance_seconds"] = Median(total_times);
  s["rounds"] = full.rounds;
  s["iterations"] = full.iterations;
  s["residuals"] = full.num_residuals;
  s["parameters"] = full.num_parameters;
  s["linear_solver"] = full.linear_solver;
  nlohmann::json phases = nlohmann::json::array();
  for (const auto& [name, seconds] : full.phase_seconds)
    phases.push_back({{"phase", name}, {"seconds", seconds}});
  s["phases"] = phases;
}

}  // namespace

nlohmann::json BenchCase(const std::string& scenario,
                         std::optional<int> snapshots,
                         uint64_t seed,
                         const BenchOptions& opt) {
  nlohmann::json j;
  const int reps = std::max(1, opt.repetitions);
  SimulationOverrides overrides;
  overrides.snapshots = snapshots;
  const auto t = Clock::now();
  const Simulation sim = Simulate(scenario, seed, overrides);
  j["scenario"] = scenario;
  j["seed"] = seed;
  j["snapshots"] = sim.dataset.snapshots.size();
  j["corners"] = sim.dataset.observations.size();
  j["simulate_seconds"] = Since(t);
  // Reading: the dataset as `solve` reads it, from a temporary folder.
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("cellcal_bench_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  WriteDataset(dir.string(), sim.dataset, &sim.truth);
  // Large cases once per step: their times are long enough to read alone.
  const bool large = sim.dataset.observations.size() > 100000;
  const int setup_reps = large ? 1 : std::min(reps, 3);
  Dataset read;
  j["read_seconds"] = MedianSeconds(setup_reps, [&] { read = ReadDataset(dir.string()); });
  const auto ti = Clock::now();
  const auto cp = CellProblem::Make(read);
  j["index_seconds"] = Since(ti);
  Initialization init;
  j["initialize_seconds"] = MedianSeconds(
      setup_reps, [&] { init = Initialize(*cp, std::vector<char>(cp->num_observations(), 0)); });
  if (!init.undetermined.empty()) throw UnsolvableError(init.undetermined);
  const std::vector<Pose> start = init.Poses();
  j["peak_mb_after_setup"] = PeakMegabytes();
  BenchEvaluation(*cp, start, large ? 1 : reps, setup_reps, opt, &j);
  BenchPlainSolve(cp, start, opt, &j);
  BenchFullSolve(cp, large ? 1 : reps, opt.threads, &j);
  j["peak_mb"] = PeakMegabytes();
  if (opt.process_seconds) j["process_seconds"] = opt.process_seconds(dir.string(), reps);
  std::filesystem::remove_all(dir);
  return j;
}

}  // namespace cellcal
