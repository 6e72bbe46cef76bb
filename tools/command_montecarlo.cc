// `cellcal montecarlo --scenario=NAME --trials=N --seed=S [--json]`: the covariance's consistency and efficiency
// over N simulated replicas, per frame kind (docs/uncertainty.md).
#include <cstdio>
#include <iostream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "solver/montecarlo.h"
#include "tools/commands.h"
#include "tools/flags.h"

namespace cellcal {

int RunMonteCarloCommand() {
  MonteCarloOptions opt;
  opt.scenario = FLAGS_scenario;
  opt.trials = FLAGS_trials;
  opt.seed = FLAGS_seed;
  opt.threads = FLAGS_threads;
  opt.progress = !FLAGS_quiet;
  if (FlagGiven("pixel_noise")) opt.overrides.pixel_noise_px = FLAGS_pixel_noise;
  if (FlagGiven("snapshots")) opt.overrides.snapshots = FLAGS_snapshots;
  MonteCarloResult r;
  try {
    r = RunMonteCarlo(opt);
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
  if (FLAGS_json) {
    nlohmann::json j;
    j["scenario"] = r.scenario;
    j["trials"] = r.trials;
    j["failed"] = r.failed;
    j["seconds"] = r.seconds;
    j["kinds"] = nlohmann::json::object();
    for (const auto& [k, s] : r.kinds)
      j["kinds"][k] = {{"samples", s.samples},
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
                       {"rmse_over_crlb_rotation", s.rmse_rotation_deg / s.crlb_rotation_deg}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("%s: %d trials (%d failed), %.1f s\n", r.scenario.c_str(), r.trials, r.failed, r.seconds);
    std::printf("%-9s %8s %8s %17s %9s %9s %9s %10s %10s %10s\n", "kind", "samples", "ANEES/dof", "95% interval", "RMSE mm", "pred mm",
                "CRLB mm", "RMSE deg", "pred deg", "CRLB deg");
    for (const auto& [k, s] : r.kinds)
      std::printf("%-9s %8ld %8.3f   [%6.3f, %6.3f] %9.4f %9.4f %9.4f %10.5f %10.5f %10.5f\n", k.c_str(), s.samples, s.anees_per_dof, s.anees_low,
                  s.anees_high, s.rmse_translation_mm, s.predicted_translation_mm, s.crlb_translation_mm, s.rmse_rotation_deg,
                  s.predicted_rotation_deg, s.crlb_rotation_deg);
  }
  return r.failed == 0 ? kExitOk : kExitNotUsable;
}

}  // namespace cellcal
