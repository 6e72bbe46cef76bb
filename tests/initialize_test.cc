// Known-answer tests of the automatic initialisation (solver/initialize.h) as a whole: on noise-free
// simulated cells (exact pixels, an exact robot, markers at their CAD offsets) every frame's first value is
// the simulated truth, whichever closed forms found it (PnP, hand-eye, propagation, averages); robot motions
// that determine no hand-eye leave it undetermined with the reason, never a value.
#include "solver/initialize.h"

#include <gtest/gtest.h>

#include <string>

#include "problems/simulation/simulator.h"
#include "test_util.h"

namespace cellcal {
namespace {

class InitializeNoiseFree : public ::testing::TestWithParam<std::string> {};

TEST_P(InitializeNoiseFree, EveryFrameIsTheTruth) {
  SimulationOverrides ov;
  ov.pixel_noise_px = 0;
  ov.robot_noise_mm = 0;
  ov.robot_noise_deg = 0;
  ov.marker_noise_mm = 0;
  ov.marker_noise_deg = 0;
  ov.snapshots = 8;
  const Simulation sim = Simulate(GetParam(), 3, ov);
  const CellProblem cp(sim.dataset);
  InitOptions opt;
  opt.threads = 1;
  const Initialization init = Initialize(cp, {}, opt);
  ASSERT_TRUE(init.undetermined.empty()) << init.undetermined[0];
  const std::vector<Pose> truth = cp.PosesFrom(sim.truth.frames);
  const std::vector<Pose> got = init.Poses();
  ASSERT_EQ(got.size(), truth.size());
  for (int f = 0; f < cp.num_frames(); ++f) test::ExpectPoseNear(got[f], truth[f], 1e-6, cp.frames()[f].name);
}

INSTANTIATE_TEST_SUITE_P(Scenarios,
                         InitializeNoiseFree,
                         ::testing::Values("eye_in_hand", "eye_to_hand", "paper_cell"));

TEST(Initialize, RotationsAboutOneAxisLeaveTheHandEyeUndetermined) {
  const CellProblem cp(test::EyeInHandWithMotions("one_axis"));
  InitOptions opt;
  opt.threads = 1;
  const Initialization init = Initialize(cp, {}, opt);
  // The hand-eye, and the chessboard that only the arm camera sees.
  ASSERT_EQ(init.undetermined.size(), 2u);
  EXPECT_NE(init.undetermined[0].find("the hand-eye transform of camera/arm is not determined"),
            std::string::npos)
      << init.undetermined[0];
  EXPECT_NE(init.undetermined[0].find("about one axis"), std::string::npos) << init.undetermined[0];
  EXPECT_NE(init.undetermined[1].find(
                "target/chessboard (on world) is not determined: no camera whose pose is known"),
            std::string::npos)
      << init.undetermined[1];
  EXPECT_FALSE(init.poses[cp.CameraFrame(0).index()].has_value());
  EXPECT_FALSE(init.poses[cp.TargetFrame(0)->index()].has_value());
}

}  // namespace
}  // namespace cellcal
