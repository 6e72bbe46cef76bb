// `cellcal simulate --scenario=NAME --seed=N --out=DIR [overrides]`: writes a simulated dataset and
// truth.yaml.
#include <iostream>

#include "io/dataset_io.h"
#include "problems/errors.h"
#include "problems/simulation/simulator.h"
#include "tools/commands.h"
#include "tools/flags.h"

namespace cellcal {

int RunSimulate() {
  RequireFlags({"out"}, "cellcal simulate --out=DIR, the directory to write the dataset into");
  if (FLAGS_scenario == "ball_tracking") return RunSimulateBallTracking();
  for (const char* f : {"cameras", "frames"})
    if (FlagGiven(f))
      throw InputError(std::string("--") + f + ": a parameter of --scenario=ball_tracking only");
  SimulationOverrides ov;
  if (FlagGiven("pixel_noise")) ov.pixel_noise_px = FLAGS_pixel_noise;
  if (FlagGiven("robot_noise_mm")) ov.robot_noise_mm = FLAGS_robot_noise_mm;
  if (FlagGiven("robot_noise_deg")) ov.robot_noise_deg = FLAGS_robot_noise_deg;
  if (FlagGiven("marker_noise_mm")) ov.marker_noise_mm = FLAGS_marker_noise_mm;
  if (FlagGiven("marker_noise_deg")) ov.marker_noise_deg = FLAGS_marker_noise_deg;
  if (FlagGiven("outliers")) ov.outliers = FLAGS_outliers;
  if (FlagGiven("intrinsics_sigma_px")) ov.intrinsics_sigma_px = FLAGS_intrinsics_sigma_px;
  if (FlagGiven("snapshots")) ov.snapshots = FLAGS_snapshots;
  const Simulation sim = Simulate(FLAGS_scenario, FLAGS_seed, ov);
  WriteDataset(FLAGS_out, sim.dataset, &sim.truth);
  std::cout << "simulated " << FLAGS_scenario << " (seed " << FLAGS_seed
            << "): " << sim.dataset.cell.cameras.size() << " cameras, " << sim.dataset.cell.targets.size()
            << " targets, " << sim.dataset.snapshots.size() << " snapshots, "
            << sim.dataset.observations.size() << " point observations, " << sim.truth.outliers.size()
            << " outliers -> " << FLAGS_out << "\n";
  return kExitOk;
}

}  // namespace cellcal
