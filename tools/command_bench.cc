// `cellcal bench [--scenario=NAME] [--snapshots=N | --sweep=N1,N2,...] [--repetitions=R] [--noreference]
// [--process] [--json]`: where the time of a calibration goes, per simulated case, with the solver's own
// formulation and the plain reference one measured side by side in the same run, so that every figure is
// also a ratio (io/bench_case.h, docs/performance.md).
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "io/bench_case.h"
#include "problems/errors.h"
#include "tools/commands.h"
#include "tools/flags.h"

DEFINE_string(sweep, "", "comma-separated snapshot counts, one case each (instead of --snapshots)");
DEFINE_int32(repetitions, 5, "repetitions of each timed step (the median is reported)");
DEFINE_bool(reference, true, "also time the plain reference formulation (slow on large cells)");
DEFINE_bool(process, false, "also time the whole `cellcal solve` process on each case");

namespace cellcal {
namespace {

// The median seconds of `repetitions` runs of this binary's `solve` on the dataset.
double ProcessSeconds(const std::string& dir, int repetitions) {
  std::vector<double> times;
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  for (int rep = 0; rep < repetitions; ++rep) {
    const auto t = std::chrono::steady_clock::now();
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
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count());
  }
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

std::vector<std::optional<int>> Sizes() {
  if (FLAGS_sweep.empty()) return {SimulationOverridesFromFlags().snapshots};
  if (FlagGiven("snapshots")) throw InputError("--sweep and --snapshots: give one of them");
  std::vector<std::optional<int>> out;
  std::stringstream in(FLAGS_sweep);
  for (std::string item; std::getline(in, item, ',');) {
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

void PrintCase(const nlohmann::json& c) {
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

int Run() {
  if (FLAGS_repetitions < 1) throw InputError("--repetitions must be >= 1");
  BenchOptions opt;
  opt.repetitions = FLAGS_repetitions;
  opt.reference = FLAGS_reference;
  opt.threads = ThreadsFromFlag();
  if (FLAGS_process) opt.process_seconds = ProcessSeconds;
  nlohmann::json out;
  out["machine"]["cores"] = std::thread::hardware_concurrency();
  out["threads"] = FLAGS_threads;
  out["cases"] = nlohmann::json::array();
  for (const auto& n : Sizes()) {
    if (!FLAGS_json)
      std::fprintf(stderr, "bench: %s%s\n", FLAGS_scenario.c_str(),
                   n ? (", " + std::to_string(*n) + " snapshots").c_str() : "");
    try {
      out["cases"].push_back(BenchCase(FLAGS_scenario, n, FLAGS_seed, opt));
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("bench: ") + e.what());
    }
  }
  if (FLAGS_json) {
    std::printf("%s\n", JsonText(out).c_str());
    return kExitOk;
  }
  for (const nlohmann::json& c : out["cases"]) PrintCase(c);
  return kExitOk;
}

}  // namespace

Command BenchCommand() {
  return {
      "bench",
      "where the time goes: reading, initialisation, evaluation, each solve round, covariance, memory; the "
      "solver's formulation against the plain reference one, side by side",
      {ScenarioFlag(), Flag("snapshots", "=N").Placeholder(), Flag("sweep", "=N1,N2,..."), SeedFlag(),
       Flag("repetitions", "=R"), Flag("reference"), Flag("process"), ThreadsFlag("threads (0 = all cores)"),
       JsonFlag()},
      Run};
}

}  // namespace cellcal
