// Errors shared by all corners of a view: a four-camera rig filming a moving board where one camera sees each
// board pose slightly perturbed (what a clock offset does to a moving board). The residual-structure test
// must find that camera and only it, a clean rig must show nothing, and with the shared error modelled as a
// per-view effect the camera's pose must be within its reported sigma (NEES), where the model without it
// reports sigmas several times too small.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "problems/random.h"
#include "problems/simulation/simulator.h"
#include "solver/bundle_adjustment.h"
#include "solver/covariance.h"
#include "solver/families/families.h"
#include "solver/residual_structure.h"
#include "solver/verdict.h"

namespace cellcal {
namespace {

constexpr int kCamera = 2;

// The multi-camera rig (0.1 px pixel noise: webcams close to the board), camera kCamera's every view made
// from the true board pose perturbed in its camera frame by rotation_rad and translation_m (1-sigma per
// axis), one draw per view.
Simulation PerturbedRig(uint64_t seed, double rotation_rad, double translation_m) {
  SimulationOverrides overrides;
  overrides.pixel_noise_px = 0.1;
  Simulation sim = Simulate("multi_camera", seed, overrides);
  const auto cp = CellProblem::Make(sim.dataset);
  const std::vector<Pose> truth = cp->PosesFrom(sim.truth.frames);
  Dataset d = cp->dataset();
  Rng rng(seed * 7 + 1);
  for (const TargetView& view : cp->views()) {
    const Image& image = cp->images()[view.image];
    if (image.camera != kCamera) continue;
    Vector6d e;
    e.head<3>() = rng.Normal3(rotation_rad);
    e.tail<3>() = rng.Normal3(translation_m);
    const Pose camera_from_target =
        WorldFrom(view.camera_chain, truth).Inverse() * WorldFrom(view.target_chain, truth);
    const CameraIntrinsics& in = sim.intrinsics[kCamera];
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int i = view.first; i < view.end; ++i)
      centroid += cp->PointInTarget(i) / static_cast<double>(view.size());
    const Pose centre(Eigen::Quaterniond::Identity(), centroid);
    const Pose moved_from_target = camera_from_target * centre * ExpPose(e) * centre.Inverse();
    for (int i = view.first; i < view.end; ++i) {
      Eigen::Vector2d clean, moved;
      const Eigen::Vector3d p = cp->PointInTarget(i);
      if (!Project(in, camera_from_target * p, &clean) || !Project(in, moved_from_target * p, &moved))
        continue;
      d.observations[i].u_px += moved.x() - clean.x();
      d.observations[i].v_px += moved.y() - clean.y();
    }
  }
  sim.dataset = std::move(d);
  return sim;
}

SolveOptions Options(SolveOptions::ViewEffect effect) {
  SolveOptions o;
  o.threads = 1;
  o.check_conventions = false;
  o.view_effect = effect;
  return o;
}

TEST(ResidualStructure, ACleanRigShowsNoSharedError) {
  SimulationOverrides overrides;
  overrides.pixel_noise_px = 0.1;
  const SolveResult r = SolveBundleAdjustment(Simulate("multi_camera", 5, overrides).dataset,
                                              Options(SolveOptions::ViewEffect::kAuto));
  ASSERT_TRUE(r.usable);
  ASSERT_GE(r.residual_structure.size(), 3u) << "the rig's cameras see the board together";
  for (const CameraResidualStructure& s : r.residual_structure) {
    EXPECT_FALSE(s.significant) << s.Describe("cam");
    EXPECT_LT(s.ratio, 1.1);  // the board poses absorb part of independent noise: at most about 1
    EXPECT_FALSE(s.modelled);
  }
  EXPECT_TRUE(r.options.view_effects.empty());
}

TEST(ResidualStructure, FindsTheCameraWhoseViewsShareAnErrorAndModelsIt) {
  const Simulation sim = PerturbedRig(5, 1e-3, 1e-3);
  const SolveResult r = SolveBundleAdjustment(sim.dataset, Options(SolveOptions::ViewEffect::kAuto));
  ASSERT_TRUE(r.usable);
  for (const CameraResidualStructure& s : r.residual_structure) {
    EXPECT_EQ(s.significant, s.camera == kCamera) << s.Describe(std::to_string(s.camera));
    EXPECT_EQ(s.modelled, s.camera == kCamera);
  }
  ASSERT_EQ(r.options.view_effects.size(), 1u);
  EXPECT_EQ(r.options.view_effects[0].camera, kCamera);
  // The learned spread of the effect is the simulated one, and the camera's pixel noise its own 0.1 px.
  const Cell& cell = sim.dataset.cell;
  const double rotation = std::sqrt(r.noise.Factor(ViewRotationGroupName(cell, kCamera))) *
                          r.options.view_effects[0].rotation_rad,
               translation = std::sqrt(r.noise.Factor(ViewTranslationGroupName(cell, kCamera))) *
                             r.options.view_effects[0].translation_m;
  for (const NoiseGroupEstimate& g : r.noise_estimates)
    std::printf("%s: declared %g estimated %g +- %g used %g redundancy %g\n", g.name.c_str(), g.declared,
                g.estimated, g.estimated_sigma, g.used, g.redundancy);
  EXPECT_NEAR(rotation, 1e-3, 0.3e-3);
  EXPECT_NEAR(translation, 1e-3, 0.3e-3);
  EXPECT_NEAR(r.noise.cameras[kCamera].image_px, 0.1, 0.02);
}

// Random per-view effects are not called systematic; one camera's focal length 2 % off, declared exact, is
// (its views' effects grow with their depth) and the verdict says "not trustworthy".
TEST(ResidualStructure, RandomEffectsAreNotSystematicAWrongFocalLengthIs) {
  int systematic = 0;
  for (uint64_t seed = 5; seed < 11; ++seed) {
    const Simulation sim = PerturbedRig(seed, 1e-3, 1e-3);
    const auto cp = CellProblem::Make(sim.dataset);
    const SolveResult r = SolveBundleAdjustment(cp, Options(SolveOptions::ViewEffect::kAuto));
    ASSERT_TRUE(r.usable);
    const auto test = TestViewEffects(*cp, r.parameters, kCamera);
    ASSERT_TRUE(test) << "seed " << seed;
    systematic += test->systematic;
  }
  EXPECT_LE(systematic, 1) << "of 6 rigs with random view effects";
  SimulationOverrides overrides;
  overrides.pixel_noise_px = 0.1;
  Simulation sim = Simulate("multi_camera", 3, overrides);
  sim.dataset.cell.cameras[kCamera].intrinsics.fx_px *= 1.02;
  sim.dataset.cell.cameras[kCamera].intrinsics.fy_px *= 1.02;
  const auto cp = CellProblem::Make(sim.dataset);
  const SolveResult r = SolveBundleAdjustment(cp, Options(SolveOptions::ViewEffect::kAuto));
  ASSERT_TRUE(r.usable);
  const auto test = TestViewEffects(*cp, r.parameters, kCamera);
  ASSERT_TRUE(test);
  EXPECT_TRUE(test->systematic) << test->Describe("cam");
  EXPECT_GT(test->depth_slope, 0.01);  // the focal length 2 % long: every view looks 2 % further away
  EXPECT_EQ(AssessSolution(r, nullptr, nullptr).rating, Rating::kNotTrustworthy);
}

// NEES of camera kCamera's pose over trials, with and without the effect modelled.
double CameraNees(SolveOptions::ViewEffect effect, int trials) {
  double nees = 0;
  int n = 0;
  for (int t = 0; t < trials; ++t) {
    const Simulation sim = PerturbedRig(100 + t, 1e-3, 1e-3);
    const auto cp = CellProblem::Make(sim.dataset);
    const SolveResult r = SolveBundleAdjustment(cp, Options(effect));
    if (!r.usable) continue;
    CovarianceOptions copt;
    copt.per_snapshot = false;
    const CovarianceReport cov = ComputeCovariance(r, copt);
    const std::vector<Pose> truth = cp->PosesFrom(sim.truth.frames);
    const FrameId frame = cp->CameraFrame(kCamera);
    const BlockCovariance* b = cov.Find(frame);
    if (!b) continue;
    const auto e = Nees(TangentError(truth[frame.index()], r.poses[frame.index()]), b->covariance);
    if (!e) continue;
    nees += *e / 6.0, ++n;
  }
  return n ? nees / n : NAN;
}

TEST(SlowViewEffect, TheSharedErrorModelledMakesTheCamerasSigmaHonest) {
  const double modelled = CameraNees(SolveOptions::ViewEffect::kAuto, 30),
               ignored = CameraNees(SolveOptions::ViewEffect::kOff, 30);
  std::printf("camera NEES per dof over 30 trials: modelled %.2f, ignored %.2f\n", modelled, ignored);
  // 30 trials x 6 dof: the 99 % band of the mean is about [0.69, 1.38].
  EXPECT_GT(modelled, 0.6);
  EXPECT_LT(modelled, 1.4);
  EXPECT_GT(ignored, 3.0) << "the study no longer shows what it is for";
}

}  // namespace
}  // namespace cellcal
