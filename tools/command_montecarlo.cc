// `cellcal montecarlo --scenario=NAME --trials=N --seed=S [--json]`: the covariance's consistency and
// efficiency over N simulated replicas, per frame kind (docs/uncertainty.md; solver/montecarlo.h); the
// ball_tracking scenario's study in command_ball_tracking.cc.
#include <cmath>
#include <cstdio>
#include <iostream>

#include "detect/rendered.h"
#include "io/montecarlo_io.h"
#include "problems/errors.h"
#include "solver/montecarlo.h"
#include "tools/commands.h"
#include "tools/flags.h"

DEFINE_int32(trials, 200, "number of simulated replicas");
DEFINE_double(declare_pixel_noise,
              0,
              "the pixel noise every replica's cell declares, px (if not given: the simulated one)");
DEFINE_double(declare_robot_noise_mm,
              0,
              "the robot translation noise the cells declare, mm (if not given: the simulated one)");
DEFINE_double(declare_robot_noise_deg,
              0,
              "the robot rotation noise the cells declare, degrees (if not given: the simulated one)");
DEFINE_bool(consider_intrinsics,
            true,
            "carry the uncertainty of fixed intrinsics into the covariance (--noconsider_intrinsics: treat "
            "them as exact)");
DEFINE_bool(baseline, false, "also run the averaging baseline on each replica and compare");
DEFINE_bool(
    verdicts,
    false,
    "solve every replica as `cellcal solve` does (the model check, the weight of what was dropped, the "
    "verdict), count the ratings, and give the kinds also over the replicas not rated \"not "
    "trustworthy\"");
DEFINE_bool(from_images,
            false,
            "render every replica's images and detect the targets in them (the image path), instead of using "
            "the simulated observations; the noise is then estimated unless --noise is given");

namespace cellcal {
namespace {

// A declared noise override: none when not given, else a value > 0.
std::optional<double> Declared(const char* flag, double value) {
  if (!FlagGiven(flag)) return std::nullopt;
  if (!(value > 0) || !std::isfinite(value))
    throw InputError(std::string("--") + flag + "=" + std::to_string(value) + ": expected a noise > 0");
  return value;
}

MonteCarloOptions OptionsFromFlags() {
  MonteCarloOptions opt;
  opt.scenario = FLAGS_scenario;
  opt.trials = FLAGS_trials;
  opt.seed = FLAGS_seed;
  opt.threads = ThreadsFromFlag();
  opt.progress = ProgressFromFlags("montecarlo " + FLAGS_scenario, "trials");
  opt.overrides = SimulationOverridesFromFlags();
  opt.declared_pixel_noise_px = Declared("declare_pixel_noise", FLAGS_declare_pixel_noise);
  opt.declared_robot_noise_mm = Declared("declare_robot_noise_mm", FLAGS_declare_robot_noise_mm);
  opt.declared_robot_noise_deg = Declared("declare_robot_noise_deg", FLAGS_declare_robot_noise_deg);
  opt.baseline = FLAGS_baseline;
  opt.consider_intrinsics = FLAGS_consider_intrinsics;
  opt.refine_intrinsics = FLAGS_refine_intrinsics;
  opt.kinematics_stages = KinematicsStagesFromFlag();
  opt.noise = NoiseFromFlag();
  opt.verdicts = FLAGS_verdicts;
  if (FLAGS_from_images) {
    // Rendered and detected: the detector's errors, not the simulated ones, so the noise must be learned.
    if (!FlagGiven("noise")) opt.noise = SolveOptions::Noise::kEstimate;
    opt.observe = DetectRenderedWithSeed;
  }
  opt.baseline_method = MethodFromFlag();
  return opt;
}

void PrintNoise(const MonteCarloResult& r) {
  std::printf(
      "noise group                               declared   estimated (mean +- spread over trials)\n");
  for (const auto& [name, n] : r.noise)
    if (n.estimable > 0)
      std::printf("  %-38s %8.4g %10.4g +- %-9.3g %s (%ld of %ld trials, redundancy %.0f)\n", name.c_str(),
                  n.declared, n.mean_estimated, n.rms_spread, n.unit.c_str(), n.estimable, n.trials,
                  n.mean_redundancy);
    else
      std::printf("  %-38s %8.4g %10s %s (too little redundancy)\n", name.c_str(), n.declared, "-",
                  n.unit.c_str());
}

void PrintBaseline(const MonteCarloResult& r) {
  std::printf("\nbaseline (%s), %d replicas where it failed outright; RMS (median) error:\n",
              FLAGS_method.c_str(), r.baseline_failed);
  std::printf("%-14s %24s %24s %24s %24s\n", "kind", "joint BA mm", "baseline mm", "joint BA deg",
              "baseline deg");
  for (const auto& [k, s] : r.kinds) {
    if (s.baseline_samples == 0) continue;
    char ba_t[64] = "                       -", ba_r[64] = "                       -";
    if (s.samples > 0) {
      std::snprintf(ba_t, sizeof(ba_t), "%11.4f (%10.4f)", s.rmse_translation_mm, s.median_translation_mm);
      std::snprintf(ba_r, sizeof(ba_r), "%11.5f (%10.5f)", s.rmse_rotation_deg, s.median_rotation_deg);
    }
    std::printf("%-14s %24s %11.4f (%10.4f) %24s %11.5f (%10.5f)\n", k.c_str(), ba_t,
                s.baseline_rmse_translation_mm, s.baseline_median_translation_mm, ba_r,
                s.baseline_rmse_rotation_deg, s.baseline_median_rotation_deg);
  }
}

void PrintKinds(const std::map<std::string, KindStatistics>& kinds) {
  std::printf("%-9s %8s %8s %17s %9s %9s %9s %10s %10s %10s\n", "kind", "samples", "ANEES/dof",
              "95% interval", "RMSE mm", "pred mm", "CRLB mm", "RMSE deg", "pred deg", "CRLB deg");
  for (const auto& [k, s] : kinds)
    if (s.samples > 0)
      std::printf("%-9s %8ld %8.3f   [%6.3f, %6.3f] %9.4f %9.4f %9.4f %10.5f %10.5f %10.5f\n", k.c_str(),
                  s.samples, s.anees_per_dof, s.anees_low, s.anees_high, s.rmse_translation_mm,
                  s.predicted_translation_mm, s.crlb_translation_mm, s.rmse_rotation_deg,
                  s.predicted_rotation_deg, s.crlb_rotation_deg);
}

void PrintVerdicts(const MonteCarloResult& r) {
  std::printf("\nverdicts:");
  for (const auto& [rating, n] : r.verdicts) std::printf("  %s %d", rating.c_str(), n);
  std::printf("\nover the trials not rated \"not trustworthy\":\n");
  if (r.kinds_trusted.empty())
    std::printf("  none\n");
  else
    PrintKinds(r.kinds_trusted);
}

// Every estimated DH parameter's RMSE against its predicted sigma and bound, and the tool point.
void PrintKinematics(const MonteCarloResult& r) {
  if (r.parameters.empty()) return;
  std::printf("\nkinematic parameters (kind kinematics: lengths in mm, angles in deg):\n");
  std::printf("  %-28s %5s %10s %10s %10s %10s\n", "parameter", "unit", "RMSE", "predicted", "CRLB",
              "RMSE/CRLB");
  for (const auto& [name, p] : r.parameters)
    std::printf("  %-28s %5s %10.4f %10.4f %10.4f %10.3f\n", name.c_str(), p.unit.c_str(), p.rmse,
                p.predicted, p.crlb, p.rmse / p.crlb);
  if (r.tool_point)
    std::printf(
        "tool point on %ld held-out poses (RMS): declared model %.3f mm / %.4f deg, calibrated %.3f mm / "
        "%.4f deg\n",
        r.tool_point->samples, r.tool_point->before_mm, r.tool_point->before_deg, r.tool_point->after_mm,
        r.tool_point->after_deg);
}

void PrintTable(const MonteCarloResult& r, bool baseline) {
  std::printf("%s: %d trials (%d failed), %.1f s\n", r.scenario.c_str(), r.trials, r.failed, r.seconds);
  PrintKinds(r.kinds);
  PrintKinematics(r);
  if (!r.verdicts.empty()) PrintVerdicts(r);
  std::printf("\n%ld of %ld observations dropped as outliers\n", r.dropped, r.observations);
  if (!r.noise.empty()) PrintNoise(r);
  if (baseline) PrintBaseline(r);
}

int Run() {
  RefuseFlagsOfOtherScenario({"robot_noise_mm", "robot_noise_deg", "snapshots", "declare_pixel_noise",
                              "declare_robot_noise_mm", "declare_robot_noise_deg", "baseline", "from_images",
                              "noise", "intrinsics_sigma_px", "refine_intrinsics", "verdicts"});
  if (FLAGS_scenario == "ball_tracking") return RunMonteCarloBallTracking(FLAGS_trials);
  const MonteCarloOptions opt = OptionsFromFlags();
  const MonteCarloResult r = RunMonteCarlo(opt);
  if (FLAGS_json)
    std::cout << JsonText(MonteCarloJson(r, opt.baseline)) << "\n";
  else
    PrintTable(r, opt.baseline);
  // The figures are printed either way; a failed replica makes them a partial answer.
  return r.failed == 0 ? kExitOk : kExitNotUsable;
}

}  // namespace

Command MonteCarloCommand() {
  const std::vector<FlagUse> flags = Flags({
      {ScenarioFlag(), Flag("trials", "=N").On(UsageLine::kBoth),
       SeedFlag("the first replica's seed (replica i uses seed + i)").On(UsageLine::kBoth),
       JsonFlag().On(UsageLine::kBoth), Flag("baseline"), MethodFlag()},
      SimulationFlags(/*placement=*/false,
                      "the simulated pixel noise, px, 1-sigma per axis (if not given: each camera's own; "
                      "ball_tracking: 0.5)"),
      {Flag("declare_pixel_noise", "=PX").Placeholder(), Flag("declare_robot_noise_mm", "=MM").Placeholder(),
       Flag("declare_robot_noise_deg", "=DEG").Placeholder(),
       ThreadsFlag("replicas solved in parallel (0 = all cores)"), QuietFlag(), Flag("from_images"),
       NoiseFlag(), Flag("consider_intrinsics"), RefineIntrinsicsFlag(), Flag("verdicts"),
       Flag("kinematics_stages", "=joint|staged")},
      BallTrackingFlags(),
  });
  return {"montecarlo",
          "consistency (NEES) and efficiency (RMSE / CRLB) of the covariance over simulated replicas", flags,
          Run, "--scenario=ball_tracking"};
}

}  // namespace cellcal
