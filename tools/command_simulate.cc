// `cellcal simulate --scenario=NAME --seed=N --out=DIR [overrides]`: writes a simulated dataset and
// truth.yaml (the ball_tracking scenario: command_ball_tracking.cc).
#include <iostream>

#include "io/dataset_io.h"
#include "problems/simulation/simulator.h"
#include "tools/commands.h"
#include "tools/flags.h"

namespace cellcal {
namespace {

int Run() {
  RefuseFlagsOfOtherScenario({"robot_noise_mm", "robot_noise_deg", "marker_noise_mm", "marker_noise_deg",
                              "outliers", "snapshots", "intrinsics_sigma_px"});
  if (FLAGS_scenario == "ball_tracking") return RunSimulateBallTracking();
  const Simulation sim = Simulate(FLAGS_scenario, FLAGS_seed, SimulationOverridesFromFlags());
  WriteDataset(FLAGS_out, sim.dataset, &sim.truth);
  std::cout << "simulated " << FLAGS_scenario << " (seed " << FLAGS_seed
            << "): " << sim.dataset.cell.cameras.size() << " cameras, " << sim.dataset.cell.targets.size()
            << " targets, " << sim.dataset.snapshots.size() << " snapshots, "
            << sim.dataset.observations.size() << " point observations, " << sim.truth.outliers.size()
            << " outliers -> " << FLAGS_out << "\n";
  return kExitOk;
}

}  // namespace

Command SimulateCommand() {
  const std::vector<FlagUse> flags = Flags({
      {ScenarioFlag(), SeedFlag().On(UsageLine::kBoth),
       OutFlag("=DIR",
               "the dataset directory to write (an existing one is replaced only when it holds nothing but a "
               "simulated dataset)")
           .On(UsageLine::kBoth)},
      SimulationFlags(/*placement=*/true),
      BallTrackingFlags(),
      {TimeOffsetFlag(
           "=cam_N:SECONDS,...",
           "ball_tracking: the cameras' true clock offsets, cam_N:SECONDS,... (camera N's frame k sees "
           "the ball at k / 30 s + the offset)")
           .On(UsageLine::kSecond)},
  });
  return {"simulate", "write a simulated dataset with ground truth (truth.yaml)", flags, Run,
          "--scenario=ball_tracking"};
}

}  // namespace cellcal
