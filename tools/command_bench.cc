// `cellcal bench [--scenario=NAME] [--snapshots=N | --sweep=N1,N2,...] [--repetitions=R] [--noreference]
// [--process] [--json]`: where the time of a calibration goes, per simulated case, with the solver's own
// formulation and the plain reference one (automatic differentiation, one block per corner, Ceres' defaults)
// measured side by side in the same run, so that every figure is also a ratio (docs/performance.md).
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "io/dataset_io.h"
#include "problems/errors.h"
#include "problems/simulator.h"
#include "solver/bundle_adjustment.h"
#include "solver/covariance.h"
#include "solver/initialize.h"
#include "solver/problem_builder.h"
#include "tools/commands.h"
#include "tools/flags.h"

DEFINE_string(sweep, "", "bench: comma-separated snapshot counts, one case each (instead of --snapshots)");
DEFINE_int32(repetitions, 5, "bench: repetitions of each timed step (the median is reported)");
DEFINE_bool(reference, true, "bench: also time the plain reference formulation (slow on large cells)");
DEFINE_bool(process, false, "bench: also time the whole `cellcal solve` process on each case");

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

// Seconds of one residual + Jacobian evaluation of every reprojection block, one thread (the median of
// `repetitions`).
double EvaluationSeconds(const CellProblem& cp,
                         const SolveOptions& opt,
                         const std::vector<Pose>& poses,
                         int repetitions) {
  ParameterTable values = RegisterUnknowns(cp, opt, poses, DeclaredIntrinsics(cp.cell()));
  const NoiseModel noise = NoiseModel::Declared(cp.cell());
  BuiltProblem built = BuildProblem(cp, opt, noise, &values, std::vector<char>(cp.num_observations(), 0),
                                    BuildPurpose::kSolve);
  std::vector<double> residuals, jacobian_storage;
  std::vector<double> times;
  for (int rep = 0; rep < repetitions; ++rep) {
    const auto t = Clock::now();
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
    times.push_back(Since(t));
  }
  return Median(times);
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

double ProcessSeconds(const std::string& dir, int repetitions) {
  std::vector<double> times;
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  for (int rep = 0; rep < repetitions; ++rep) {
    const auto t = Clock::now();
    const pid_t pid = fork();
    if (pid == 0) {
      // Its summary is not this command's output.
      const int null = open("/dev/null", O_WRONLY);
      if (null >= 0) dup2(null, 1), dup2(null, 2);
      const std::string dataset = "--dataset=" + dir, out = "--out=" + dir + "/result.yaml";
      execl(self.c_str(), self.c_str(), "solve", dataset.c_str(), out.c_str(), "--quiet",
            static_cast<char*>(nullptr));
      _exit(127);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
      throw InputError("bench: `cellcal solve` on the case failed (exit " +
                       std::to_string(WEXITSTATUS(status)) + ")");
    times.push_back(Since(t));
  }
  return Median(times);
}

nlohmann::json BenchCase(const std::string& scenario, std::optional<int> snapshots, uint64_t seed) {
  nlohmann::json j;
  const int reps = std::max(1, FLAGS_repetitions);
  SimulationOverrides overrides;
  overrides.snapshots = snapshots;
  auto t = Clock::now();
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
  std::vector<double> read_times;
  Dataset read;
  for (int rep = 0; rep < setup_reps; ++rep) {
    t = Clock::now();
    read = ReadDataset(dir.string());
    read_times.push_back(Since(t));
  }
  j["read_seconds"] = Median(read_times);
  t = Clock::now();
  const auto cp = CellProblem::Make(read);
  j["index_seconds"] = Since(t);
  std::vector<double> init_times;
  Initialization init;
  for (int rep = 0; rep < setup_reps; ++rep) {
    t = Clock::now();
    init = Initialize(*cp, std::vector<char>(cp->num_observations(), 0));
    init_times.push_back(Since(t));
  }
  j["initialize_seconds"] = Median(init_times);
  if (!init.undetermined.empty()) throw UnsolvableError(init.undetermined);
  const std::vector<Pose> start = init.Poses();
  j["peak_mb_after_setup"] = PeakMegabytes();
  const double corners = static_cast<double>(cp->num_observations());

  // One residual + Jacobian evaluation per corner.
  SolveOptions fast, reference;
  reference.formulation = SolveOptions::Formulation::kReference;
  const double eval_fast = EvaluationSeconds(*cp, fast, start, large ? 1 : reps);
  j["evaluate"]["fast_ns_per_corner"] = 1e9 * eval_fast / corners;
  if (FLAGS_reference) {
    const double eval_reference = EvaluationSeconds(*cp, reference, start, setup_reps);
    j["evaluate"]["reference_ns_per_corner"] = 1e9 * eval_reference / corners;
    j["evaluate"]["ratio"] = eval_reference / eval_fast;
  }

  // One plain solve (declared noise, no loss, no rejection) from the same start, both formulations.
  auto plain = [&](SolveOptions opt) {
    opt.noise = SolveOptions::Noise::kDeclared;
    opt.outlier_sigma = 0;
    opt.check_conventions = false;
    opt.threads = FLAGS_threads;
    return SolveBundleAdjustment(cp, opt, &start);
  };
  const SolveResult plain_fast = plain(fast);
  j["plain_solve"]["fast_seconds"] = PhaseTotal(plain_fast, "round");
  j["plain_solve"]["fast_iterations"] = plain_fast.iterations;
  j["plain_solve"]["linear_solver"] = plain_fast.linear_solver;
  j["peak_mb_after_plain_solve"] = PeakMegabytes();
  if (FLAGS_reference) {
    const SolveResult plain_reference = plain(reference);
    j["plain_solve"]["reference_seconds"] = PhaseTotal(plain_reference, "round");
    j["plain_solve"]["reference_iterations"] = plain_reference.iterations;
    j["plain_solve"]["reference_linear_solver"] = plain_reference.linear_solver;
    j["plain_solve"]["ratio"] = PhaseTotal(plain_reference, "round") / PhaseTotal(plain_fast, "round");
    CovarianceOptions copt;
    const CovarianceReport cov = ComputeCovariance(plain_fast, copt);
    if (cov.observable)
      j["plain_solve"]["largest_difference_sigmas"] =
          LargestDifferenceInSigmas(plain_fast, plain_reference, cov);
  }

  // The whole solve as `cellcal solve` runs it (from no guess, noise estimated, outliers rejected), and the
  // covariance, `repetitions` times on small cases.
  const int solve_reps = large ? 1 : reps;
  std::vector<double> solve_times, covariance_times, total_times;
  SolveResult full;
  for (int rep = 0; rep < solve_reps; ++rep) {
    SolveOptions opt;
    opt.threads = FLAGS_threads;
    t = Clock::now();
    full = SolveBundleAdjustment(cp, opt);
    solve_times.push_back(Since(t));
    const auto tc = Clock::now();
    CovarianceOptions copt;
    const CovarianceReport cov = ComputeCovariance(full, copt);
    covariance_times.push_back(Since(tc));
    total_times.push_back(Since(t));
  }
  j["solve"]["seconds"] = Median(solve_times);
  j["solve"]["covariance_seconds"] = Median(covariance_times);
  j["solve"]["solve_and_covariance_seconds"] = Median(total_times);
  j["solve"]["rounds"] = full.rounds;
  j["solve"]["iterations"] = full.iterations;
  j["solve"]["residuals"] = full.num_residuals;
  j["solve"]["parameters"] = full.num_parameters;
  j["solve"]["linear_solver"] = full.linear_solver;
  nlohmann::json phases = nlohmann::json::array();
  for (const auto& [name, seconds] : full.phase_seconds)
    phases.push_back({{"phase", name}, {"seconds", seconds}});
  j["solve"]["phases"] = phases;
  j["peak_mb"] = PeakMegabytes();
  if (FLAGS_process) j["process_seconds"] = ProcessSeconds(dir.string(), reps);
  std::filesystem::remove_all(dir);
  return j;
}

std::vector<int> SweepSizes() {
  std::vector<int> out;
  std::stringstream in(FLAGS_sweep);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      size_t used = 0;
      const int n = std::stoi(item, &used);
      if (used != item.size() || n < 1) throw std::invalid_argument(item);
      out.push_back(n);
    } catch (const std::exception&) {
      throw InputError("--sweep=" + FLAGS_sweep +
                       ": expected snapshot counts >= 1 separated by commas, got '" + item + "'");
    }
  }
  return out;
}

}  // namespace

int RunBench() {
  if (FLAGS_repetitions < 1) throw InputError("--repetitions must be >= 1");
  std::vector<std::optional<int>> sizes;
  if (!FLAGS_sweep.empty()) {
    if (FlagGiven("snapshots")) throw InputError("--sweep and --snapshots: give one of them");
    for (int n : SweepSizes()) sizes.push_back(n);
  } else {
    sizes.push_back(FlagGiven("snapshots") ? std::optional<int>(FLAGS_snapshots) : std::nullopt);
  }
  nlohmann::json out;
  out["machine"]["cores"] = std::thread::hardware_concurrency();
  out["threads"] = FLAGS_threads;
  out["cases"] = nlohmann::json::array();
  for (const auto& n : sizes) {
    if (!FLAGS_json)
      std::fprintf(stderr, "bench: %s%s\n", FLAGS_scenario.c_str(),
                   n ? (", " + std::to_string(*n) + " snapshots").c_str() : "");
    try {
      out["cases"].push_back(BenchCase(FLAGS_scenario, n, FLAGS_seed));
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("bench: ") + e.what());
    }
  }
  if (FLAGS_json) {
    std::printf("%s\n", JsonText(out).c_str());
    return kExitOk;
  }
  for (const nlohmann::json& c : out["cases"]) {
    std::printf("%s, %d snapshots, %d corners\n", c["scenario"].get<std::string>().c_str(),
                c["snapshots"].get<int>(), c["corners"].get<int>());
    std::printf("  read %.3f s, initialise %.3f s\n", c["read_seconds"].get<double>(),
                c["initialize_seconds"].get<double>());
    std::printf("  evaluation %.0f ns per corner", c["evaluate"]["fast_ns_per_corner"].get<double>());
    if (c["evaluate"].contains("ratio"))
      std::printf(" (reference %.0f ns, %.1fx)", c["evaluate"]["reference_ns_per_corner"].get<double>(),
                  c["evaluate"]["ratio"].get<double>());
    std::printf("\n  plain solve %.3f s", c["plain_solve"]["fast_seconds"].get<double>());
    if (c["plain_solve"].contains("ratio"))
      std::printf(" (reference %.3f s, %.1fx)", c["plain_solve"]["reference_seconds"].get<double>(),
                  c["plain_solve"]["ratio"].get<double>());
    std::printf("\n  solve %.3f s, covariance %.3f s, peak %.0f MB\n", c["solve"]["seconds"].get<double>(),
                c["solve"]["covariance_seconds"].get<double>(), c["peak_mb"].get<double>());
    for (const nlohmann::json& p : c["solve"]["phases"])
      std::printf("    %-40s %.3f s\n", p["phase"].get<std::string>().c_str(), p["seconds"].get<double>());
    if (c.contains("process_seconds"))
      std::printf("  `cellcal solve` process %.3f s\n", c["process_seconds"].get<double>());
  }
  return kExitOk;
}

}  // namespace cellcal
