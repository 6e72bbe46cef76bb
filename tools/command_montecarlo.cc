// `cellcal montecarlo --scenario=NAME --trials=N --seed=S [--json]`: the covariance's consistency and
// efficiency over N simulated replicas, per frame kind (docs/uncertainty.md).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "detect/rendered.h"
#include "problems/errors.h"
#include "solver/montecarlo.h"
#include "tools/commands.h"
#include "tools/flags.h"

namespace cellcal {

int RunMonteCarloCommand() {
  if (FLAGS_scenario == "ball_tracking") return RunMonteCarloBallTracking();
  for (const char* f : {"cameras", "frames"})
    if (FlagGiven(f))
      throw InputError(std::string("--") + f + ": a parameter of --scenario=ball_tracking only");
  MonteCarloOptions opt;
  opt.scenario = FLAGS_scenario;
  opt.trials = FLAGS_trials;
  opt.seed = FLAGS_seed;
  opt.threads = FLAGS_threads;
  if (!FLAGS_quiet)
    opt.progress = [](size_t done, size_t total) {
      if (done % 10 == 0 || done == total)
        std::fprintf(stderr, "montecarlo %s: %zu/%zu trials\n", FLAGS_scenario.c_str(), done, total);
    };
  if (FlagGiven("pixel_noise")) opt.overrides.pixel_noise_px = FLAGS_pixel_noise;
  if (FlagGiven("snapshots")) opt.overrides.snapshots = FLAGS_snapshots;
  if (FlagGiven("robot_noise_mm")) opt.overrides.robot_noise_mm = FLAGS_robot_noise_mm;
  if (FlagGiven("robot_noise_deg")) opt.overrides.robot_noise_deg = FLAGS_robot_noise_deg;
  auto declared = [](const char* flag, double value) -> std::optional<double> {
    if (!FlagGiven(flag)) return std::nullopt;
    if (!(value > 0) || !std::isfinite(value))
      throw InputError(std::string("--") + flag + "=" + std::to_string(value) + ": expected a noise > 0");
    return value;
  };
  opt.declared_pixel_noise_px = declared("declare_pixel_noise", FLAGS_declare_pixel_noise);
  opt.declared_robot_noise_mm = declared("declare_robot_noise_mm", FLAGS_declare_robot_noise_mm);
  opt.declared_robot_noise_deg = declared("declare_robot_noise_deg", FLAGS_declare_robot_noise_deg);
  opt.baseline = FLAGS_baseline;
  if (FlagGiven("intrinsics_sigma_px")) opt.overrides.intrinsics_sigma_px = FLAGS_intrinsics_sigma_px;
  opt.consider_intrinsics = FLAGS_consider_intrinsics;
  opt.refine_intrinsics = FLAGS_refine_intrinsics;
  opt.noise = NoiseFromFlag();
  if (FLAGS_from_images) {
    // Rendered and detected: the detector's errors, not the simulated ones, so the noise must be learned.
    if (!FlagGiven("noise")) opt.noise = SolveOptions::Noise::kEstimate;
    opt.observe = [](const Simulation& sim, uint64_t seed) {
      RenderOptions ro;
      ro.seed = seed;
      return DetectRendered(sim, ro);
    };
  }
  int method = 0;
  if (!ParseBaselineMethodFlag(&method)) return kExitBadInput;
  opt.baseline_method =
      method == 1 ? BaselineOptions::Method::kPerImage : BaselineOptions::Method::kPerMarker;
  const MonteCarloResult r = RunMonteCarlo(opt);
  if (FLAGS_json) {
    nlohmann::json j;
    j["scenario"] = r.scenario;
    j["trials"] = r.trials;
    j["failed"] = r.failed;
    j["seconds"] = r.seconds;
    j["observations"] = r.observations;
    j["dropped"] = r.dropped;
    j["noise"] = nlohmann::json::object();
    for (const auto& [name, n] : r.noise)
      j["noise"][name] = {{"unit", n.unit},
                          {"declared", n.declared},
                          {"trials", n.trials},
                          {"estimable", n.estimable},
                          {"mean_estimated", n.mean_estimated},
                          {"rms_spread", n.rms_spread},
                          {"mean_redundancy", n.mean_redundancy}};
    j["kinds"] = nlohmann::json::object();
    for (const auto& [k, s] : r.kinds)
      j["kinds"][k] = {
          {"samples", s.samples},
          {"anees_per_dof", s.anees_per_dof},
          {"anees_interval", {s.anees_low, s.anees_high}},
          {"rmse_translation_mm", s.rmse_translation_mm},
          {"predicted_translation_mm", s.predicted_translation_mm},
          {"crlb_translation_mm", s.crlb_translation_mm},
          {"rmse_rotation_deg", s.rmse_rotation_deg},
          {"predicted_rotation_deg", s.predicted_rotation_deg},
          {"crlb_rotation_deg", s.crlb_rotation_deg},
          {"rmse_over_predicted_translation", s.rmse_translation_mm / s.predicted_translation_mm},
          {"rmse_over_predicted_rotation", s.rmse_rotation_deg / s.predicted_rotation_deg},
          {"rmse_over_crlb_translation", s.rmse_translation_mm / s.crlb_translation_mm},
          {"rmse_over_crlb_rotation", s.rmse_rotation_deg / s.crlb_rotation_deg},
          {"median_translation_mm", s.median_translation_mm},
          {"median_rotation_deg", s.median_rotation_deg}};
    if (opt.baseline) {
      j["baseline_failed"] = r.baseline_failed;
      for (const auto& [k, s] : r.kinds) {
        if (s.baseline_samples == 0) continue;
        auto& e = j["kinds"][k];
        e["baseline_samples"] = s.baseline_samples;
        e["baseline_rmse_translation_mm"] = s.baseline_rmse_translation_mm;
        e["baseline_rmse_rotation_deg"] = s.baseline_rmse_rotation_deg;
        e["baseline_median_translation_mm"] = s.baseline_median_translation_mm;
        e["baseline_median_rotation_deg"] = s.baseline_median_rotation_deg;
        if (s.samples > 0) {
          e["ratio_translation"] =
              s.rmse_translation_mm / s.baseline_rmse_translation_mm;  // joint BA / baseline
          e["ratio_rotation"] = s.rmse_rotation_deg / s.baseline_rmse_rotation_deg;
        }
      }
    }
    std::cout << JsonText(j) << "\n";
  } else {
    std::printf("%s: %d trials (%d failed), %.1f s\n", r.scenario.c_str(), r.trials, r.failed, r.seconds);
    std::printf("%-9s %8s %8s %17s %9s %9s %9s %10s %10s %10s\n", "kind", "samples", "ANEES/dof",
                "95% interval", "RMSE mm", "pred mm", "CRLB mm", "RMSE deg", "pred deg", "CRLB deg");
    for (const auto& [k, s] : r.kinds)
      if (s.samples > 0)
        std::printf("%-9s %8ld %8.3f   [%6.3f, %6.3f] %9.4f %9.4f %9.4f %10.5f %10.5f %10.5f\n", k.c_str(),
                    s.samples, s.anees_per_dof, s.anees_low, s.anees_high, s.rmse_translation_mm,
                    s.predicted_translation_mm, s.crlb_translation_mm, s.rmse_rotation_deg,
                    s.predicted_rotation_deg, s.crlb_rotation_deg);
    std::printf("\n%ld of %ld observations dropped as outliers\n", r.dropped, r.observations);
    if (!r.noise.empty()) {
      std::printf(
          "noise group                               declared   estimated (mean +- spread over trials)\n");
      for (const auto& [name, n] : r.noise)
        if (n.estimable > 0)
          std::printf("  %-38s %8.4g %10.4g +- %-9.3g %s (%ld of %ld trials, redundancy %.0f)\n",
                      name.c_str(), n.declared, n.mean_estimated, n.rms_spread, n.unit.c_str(), n.estimable,
                      n.trials, n.mean_redundancy);
        else
          std::printf("  %-38s %8.4g %10s %s (too little redundancy)\n", name.c_str(), n.declared, "-",
                      n.unit.c_str());
    }
    if (opt.baseline) {
      std::printf("\nbaseline (%s), %d replicas where it failed outright; RMS (median) error:\n",
                  FLAGS_method.c_str(), r.baseline_failed);
      std::printf("%-14s %24s %24s %24s %24s\n", "kind", "joint BA mm", "baseline mm", "joint BA deg",
                  "baseline deg");
      for (const auto& [k, s] : r.kinds) {
        if (s.baseline_samples == 0) continue;
        char ba_t[64] = "                       -", ba_r[64] = "                       -";
        if (s.samples > 0) {
          std::snprintf(ba_t, sizeof(ba_t), "%11.4f (%10.4f)", s.rmse_translation_mm,
                        s.median_translation_mm);
          std::snprintf(ba_r, sizeof(ba_r), "%11.5f (%10.5f)", s.rmse_rotation_deg, s.median_rotation_deg);
        }
        std::printf("%-14s %24s %11.4f (%10.4f) %24s %11.5f (%10.5f)\n", k.c_str(), ba_t,
                    s.baseline_rmse_translation_mm, s.baseline_median_translation_mm, ba_r,
                    s.baseline_rmse_rotation_deg, s.baseline_median_rotation_deg);
      }
    }
  }
  return r.failed == 0 ? kExitOk : kExitNotUsable;
}

}  // namespace cellcal
