// The state the stages of a solve share (solve_stages.h): the problem and its options, the current values of
// every unknown, the noise model, the dropped observations, and the result as it is filled in, with the
// bookkeeping of rounds and phase times.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "solver/initialize.h"
#include "solver/solve_once.h"
#include "solver/solve_result.h"
#include "solver/subsample.h"

namespace cellcal {

struct SolveState {
  SolveState(std::shared_ptr<const CellProblem> problem,
             const SolveOptions& options,
             const std::vector<Pose>* start);

  std::shared_ptr<const CellProblem> problem_ptr;
  const CellProblem& problem;
  SolveOptions options;            // a copy: the solve adds what it learns to model (view_effects)
  const std::vector<Pose>* start;  // the given start, or null for the automatic initialisation
  const bool estimate;             // the noise is learned from the data
  const bool reject;               // outliers are rejected
  SolveOptions plain;              // the options of a plain round (no loss but the options' own)
  // The options of a robust round: a Cauchy loss of robust_start.cauchy_scale_sigmas per point, looser
  // tolerances (it only has to find which points fit; the plain rounds after it converge tightly).
  SolveOptions robust;

  // per observation: left out as an outlier, or (while the noise is learned on a subset) of a snapshot
  // outside it
  std::vector<char> dropped;
  Subsample subsample;  // the subset the noise is being learned on (its `excluded` cleared once finished)
  std::optional<Initialization> checked;  // the declared reading's, when the convention check made it
  std::vector<PnpMeasurement> measured;   // the initialisation's PnP of the images
  std::vector<CameraIntrinsics> start_intrinsics;
  ParameterTable values;
  NoiseModel declared, noise;
  // Camera noise groups (by name) whose oblique part the noise learning left out once: never taken again.
  std::set<std::string> without_oblique;
  // What the data do not determine at the first values (the reasons given if the first solution agrees).
  std::vector<std::string> unobservable_at_start;
  int round = 0;
  SolveResult result;
  // The normal equations the last variance step built and the state they were built at: the answer's
  // observability check takes them where nothing has changed since (nor a solve run: each one drops them).
  struct KeptNormal {
    std::shared_ptr<NormalEquations> normal;
    std::vector<bool> in_problem;  // BuiltProblem::in_problem
    ParameterTable values;
    NoiseModel noise;
    std::vector<char> dropped;
  };
  std::optional<KeptNormal> kept_normal;

  // Time since the last mark, under a name.
  void Mark(const std::string& name);
  // A round's figures in the result: its build and solve times (the time before it under `before`), costs,
  // iterations and termination.
  void Record(const Round& r, int number, const char* kind, const char* before);
  // One solve from the current values (or those of `on`) under `noise`, recorded as the next round.
  void Solve(const SolveOptions& options,
             const NoiseModel& noise,
             const char* kind,
             const char* before,
             ParameterTable* on = nullptr);
  bool usable() const { return result.usable; }
  // The initialisation's options on the solve's threads.
  InitOptions InitOptionsOfSolve() const;
  double Elapsed() const { return SecondsSince(start_time_); }  // seconds since the solve began

 private:
  std::chrono::steady_clock::time_point start_time_, last_mark_;
};

}  // namespace cellcal
