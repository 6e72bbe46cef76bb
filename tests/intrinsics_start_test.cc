// The Zhang start of a joint refine (solver/intrinsics_start.h): from declared intrinsics far off, the start
// lies much nearer the truth, and a long run is started from a few dozen of its views (OpenCV's calibration
// solves a dense system of six unknowns per view: 600 views took minutes).
#include "solver/intrinsics_start.h"

#include <gtest/gtest.h>

#include <cmath>

#include "problems/simulation/simulator.h"

namespace cellcal {
namespace {

TEST(IntrinsicsStart, ALongRunStartsFromFortyViewsNearerTheTruth) {
  SimulationOverrides ov;
  ov.snapshots = 300;
  const Simulation sim = Simulate("eye_in_hand", 2, ov);
  Dataset d = sim.dataset;
  for (Camera& c : d.cell.cameras) {  // nominal values far off
    c.intrinsics.fx_px *= 0.8, c.intrinsics.fy_px *= 0.8;
    c.intrinsics.cx_px += 30;
    if (!c.intrinsics.distortion.empty()) c.intrinsics.distortion[0] += 0.3;
  }
  const auto cp = CellProblem::Make(std::move(d));
  std::vector<std::string> log;
  const std::vector<CameraIntrinsics> start = IntrinsicsStart(*cp, &log);
  ASSERT_FALSE(log.empty());
  EXPECT_NE(log[0].find("on 40 views"), std::string::npos) << log[0];
  for (int c = 0; c < cp->num_cameras(); ++c) {
    const CameraIntrinsics &truth = sim.intrinsics[c], &declared = cp->cell().cameras[c].intrinsics;
    if (start[c].fx_px == declared.fx_px) continue;  // not started from its views
    const double off = std::hypot(declared.fx_px - truth.fx_px, declared.cx_px - truth.cx_px);
    EXPECT_LT(std::hypot(start[c].fx_px - truth.fx_px, start[c].cx_px - truth.cx_px), 0.5 * off)
        << cp->cell().cameras[c].name;
  }
}

}  // namespace
}  // namespace cellcal
