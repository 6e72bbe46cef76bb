// The `ball_tracking` scenario of `cellcal simulate` and `cellcal montecarlo` (docs/localisation.md): a
// calibration, the ball's detections and its true trajectory written as a dataset (io/ball_tracking_io.h),
// and the Monte Carlo study of the triangulation against the Cramer-Rao bound
// (solver/localise/ball_tracking.h).
#include <cstdio>
#include <iostream>
#include <sstream>

#include "io/ball_tracking_io.h"
#include "io/montecarlo_io.h"
#include "io/text_format.h"
#include "problems/errors.h"
#include "solver/localise/ball_tracking.h"
#include "tools/commands.h"
#include "tools/flags.h"

namespace cellcal {
namespace {

// --time_offset=cam_N:SECONDS,...: the cameras' true clock offsets.
void TimeOffsetsFromFlag(BallTrackingOptions* opt) {
  if (FLAGS_time_offset.empty()) return;
  std::stringstream ss(FLAGS_time_offset);
  for (std::string item; std::getline(ss, item, ',');) {
    const size_t colon = item.find(':');
    const auto v = colon == std::string::npos ? std::nullopt : ParseDouble(item.substr(colon + 1));
    const std::string name = item.substr(0, colon);
    const auto index = name.rfind("cam_", 0) == 0 ? ParseInt(name.substr(4)) : std::nullopt;
    if (!v || !index || *index < 0 || *index >= opt->cameras)
      throw InputError("--time_offset: '" + item + "': expected cam_N:SECONDS with N below --cameras");
    opt->time_offsets_s.resize(opt->cameras, 0.0);
    opt->time_offsets_s[*index] = *v;
  }
  if (const std::string e = opt->Check(); !e.empty()) throw InputError("--time_offset: " + e);
}

void PrintTable(const BallTrackingMonteCarlo& mc, const BallTrackingOptions& opt) {
  std::printf("ball_tracking: %d trials, %d cameras, %d frames, pixel noise %g px\n", mc.trials, opt.cameras,
              opt.frames, opt.pixel_noise_px);
  std::printf("%-18s %8s %9s %17s %9s %9s %9s %11s %12s\n", "cameras", "points", "ANEES/dof", "95% interval",
              "RMSE mm", "pred mm", "CRLB mm", "RMSE/CRLB", "pairwise mm");
  for (const auto& [name, s] :
       {std::make_pair("known", mc.known_cameras), std::make_pair("uncertain", mc.uncertain_cameras)})
    std::printf("%-18s %8ld %9.3f   [%6.3f, %6.3f] %9.3f %9.3f %9.3f %11.3f %12.3f\n", name, s.points,
                s.anees_per_dof, s.anees_low, s.anees_high, s.rmse_mm, s.predicted_mm, s.crb_mm,
                s.rmse_mm / s.crb_mm, s.baseline_rmse_mm);
}

}  // namespace

int RunSimulateBallTracking() {
  BallTrackingOptions opt = BallTrackingOptionsFromFlags();
  TimeOffsetsFromFlag(&opt);
  const BallTrackingSimulation sim = SimulateBallTracking(FLAGS_seed, opt);
  WriteBallTrackingDataset(FLAGS_out, sim, FLAGS_seed);
  std::cout << "simulated ball_tracking (seed " << FLAGS_seed << "): " << opt.cameras << " cameras, "
            << sim.trajectory.size() << " frames, " << sim.detections.size() << " detections -> " << FLAGS_out
            << "\n";
  return kExitOk;
}

int RunMonteCarloBallTracking(int trials) {
  BallTrackingOptions opt = BallTrackingOptionsFromFlags();
  opt.threads = ThreadsFromFlag();
  const BallTrackingMonteCarlo mc = RunBallTrackingMonteCarlo(opt, trials, FLAGS_seed);
  if (FLAGS_json)
    std::cout << JsonText(BallTrackingMonteCarloJson(mc, opt)) << "\n";
  else
    PrintTable(mc, opt);
  return kExitOk;
}

}  // namespace cellcal
