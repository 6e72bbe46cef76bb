// The averaging baseline is a real method, not a straw man: on noise-free data it recovers the truth (both
// variants); on the noisy paper cell the joint bundle adjustment beats it on the object pose; it refuses a
// dataset without a robot.
#include "solver/baseline.h"

#include <gtest/gtest.h>

#include "problems/errors.h"
#include "problems/simulation/simulator.h"
#include "solver/bundle_adjustment.h"
#include "solver/compare.h"

namespace cellcal {
namespace {

class NoiseFreeBaseline : public ::testing::TestWithParam<BaselineOptions::Method> {};

TEST_P(NoiseFreeBaseline, RecoversTheTruth) {
  SimulationOverrides ov;
  ov.pixel_noise_px = 0, ov.robot_noise_mm = 0, ov.robot_noise_deg = 0, ov.marker_noise_mm = 0,
  ov.marker_noise_deg = 0;
  const Simulation sim = Simulate("paper_cell", 3, ov);
  BaselineOptions opt;
  opt.method = GetParam();
  const BaselineResult b = RunBaseline(CellProblem(sim.dataset), opt);
  EXPECT_TRUE(b.notes.empty()) << b.notes[0];
  std::set<FrameKind> kinds;
  for (const FrameError& e : CompareFrames(sim.truth.frames, b.frames)) {
    kinds.insert(e.kind);
    EXPECT_LT(e.translation_error_mm, 1e-3) << e.name;
    EXPECT_LT(e.rotation_error_deg, 1e-4) << e.name;
  }
  EXPECT_EQ(kinds, (std::set<FrameKind>{FrameKind::kCamera, FrameKind::kHandEye, FrameKind::kTarget,
                                        FrameKind::kObject}));
  ASSERT_EQ(b.global_objects.size(), 1u);
  const Pose truth = sim.truth.frames.Find("object/box@session_0")->parent_from_frame;
  EXPECT_LT((b.global_objects.begin()->second.translation - truth.translation).norm(), 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Methods,
                         NoiseFreeBaseline,
                         ::testing::Values(BaselineOptions::Method::kPerMarker,
                                           BaselineOptions::Method::kPerImage));

TEST(Baseline, JointBundleAdjustmentBeatsItOnThePaperCell) {
  double ba = 0, base = 0;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    const Simulation sim = Simulate("paper_cell", seed, {});
    SolveOptions so;
    so.threads = 1;
    const SolveResult r = SolveBundleAdjustment(sim.dataset, so);
    const BaselineResult b = RunBaseline(CellProblem(sim.dataset), {});
    for (const FrameError& e : CompareFrames(sim.truth.frames, r.frames))
      if (e.kind == FrameKind::kObject) ba += e.translation_error_mm * e.translation_error_mm;
    for (const FrameError& e : CompareFrames(sim.truth.frames, b.frames))
      if (e.kind == FrameKind::kObject) base += e.translation_error_mm * e.translation_error_mm;
  }
  EXPECT_LT(ba, base);
  std::printf("object RMS over 10 seeds: joint BA %.3f mm, baseline %.3f mm\n", std::sqrt(ba / 10),
              std::sqrt(base / 10));
}

TEST(Baseline, NeedsARobot) {
  EXPECT_THROW(RunBaseline(CellProblem(Simulate("multi_camera", 1, {}).dataset), {}), UnsolvableError);
}

}  // namespace
}  // namespace cellcal
