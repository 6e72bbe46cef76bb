// One variance-component step against its closed form. With a single noise group (a camera's pixels, the
// robot exact), the redundancy numbers sum to residuals - parameters and the step's estimate is the
// a-posteriori factor times the declared sigma, sigma0 = sqrt(2 cost / (m - n)), with its own sigma estimate
// * sqrt(2 / (m - n)) / 2; a held group keeps its declared value but reports the same estimate.
#include "solver/variance_components.h"

#include <gtest/gtest.h>

#include <cmath>

#include "problems/random.h"
#include "problems/simulation/simulator.h"
#include "solver/bundle_adjustment.h"
#include "solver/normal_equations.h"
#include "solver/problem_builder.h"

namespace cellcal {
namespace {

struct OneGroup {
  SolveResult solved;
  BuiltProblem built;
  ParameterTable values;
};

// The eye-in-hand cell with an exact robot and pixels three times noisier than declared, solved under the
// declared noise without outlier rejection.
OneGroup SolvedWithOneGroup() {
  SimulationOverrides ov;
  ov.robot_noise_mm = 0;
  ov.robot_noise_deg = 0;
  Simulation sim = Simulate("eye_in_hand", 3, ov);
  // Twice the declared variance more, on top of the simulated noise: 3x the declared variance in all.
  Rng rng(7);
  const double extra_px = std::sqrt(2.0) * sim.dataset.cell.cameras[0].pixel_noise_px;
  for (Observation& o : sim.dataset.observations) {
    o.u_px += extra_px * rng.Normal();
    o.v_px += extra_px * rng.Normal();
  }
  SolveOptions opt;
  opt.noise = SolveOptions::Noise::kDeclared;
  opt.outlier_sigma = 0;
  opt.threads = 1;
  OneGroup g;
  g.solved = SolveBundleAdjustment(sim.dataset, opt);
  g.values = g.solved.parameters;
  g.built = BuildProblem(*g.solved.problem, opt, g.solved.noise, &g.values, g.solved.dropped);
  return g;
}

TEST(VarianceComponents, OneGroupsStepIsTheAPosterioriFactorOnTheDeclaredSigma) {
  OneGroup g = SolvedWithOneGroup();
  ASSERT_TRUE(g.solved.usable);
  const CellProblem& cp = *g.solved.problem;
  const NormalEquations normal(cp, &g.built, &g.values, 1e-9, 1);
  ASSERT_TRUE(normal.observable());
  const NoiseModel declared = NoiseModel::Declared(cp.cell());
  NoiseModel noise = g.solved.noise;
  const VarianceStep step =
      EstimateVarianceComponents(g.built, normal, declared, VarianceOptions(), {}, &noise);
  ASSERT_EQ(step.estimates.size(), 1u);
  const NoiseGroupEstimate& e = step.estimates[0];
  EXPECT_EQ(e.kind, NoiseGroupKind::kCameraPixels);
  const double dof = static_cast<double>(g.solved.num_residuals - g.solved.num_parameters);
  const double sigma0 = std::sqrt(2.0 * g.solved.final_cost / dof);
  const double declared_px = cp.cell().cameras[0].pixel_noise_px;
  EXPECT_GT(sigma0, 1.3);  // the pixels are noisier than declared
  EXPECT_NEAR(e.redundancy, dof, 1e-6 * dof);
  EXPECT_NEAR(e.estimated, sigma0 * declared_px, 1e-9 * e.estimated);
  EXPECT_NEAR(e.estimated_sigma, e.estimated * std::sqrt(2.0 / dof) / 2.0, 1e-6 * e.estimated_sigma);
  EXPECT_NEAR(noise.cameras[0].image_px, e.estimated, 1e-12);  // applied
  EXPECT_NEAR(e.used, e.estimated, 1e-12);
  EXPECT_NEAR(step.max_change, sigma0 * sigma0 - 1.0, 1e-9);
  // Held: the declared value stays, the estimate is still reported.
  NoiseModel held_noise = g.solved.noise;
  const VarianceStep held =
      EstimateVarianceComponents(g.built, normal, declared, VarianceOptions(), {{1}, true, {}}, &held_noise);
  ASSERT_EQ(held.estimates.size(), 1u);
  EXPECT_NEAR(held.estimates[0].estimated, e.estimated, 1e-12);
  EXPECT_EQ(held.estimates[0].used, declared_px);
  EXPECT_TRUE(held.estimates[0].agrees_with_declared);
  EXPECT_EQ(held_noise.cameras[0].image_px, declared_px);
  EXPECT_EQ(held.max_change_in_sigmas, 0.0);
}

// An oblique part the pixels do not show is left out and reported so (the solve then never takes it again,
// which ends the 2-cycle of a part near its significance threshold); a group named in without_oblique gets
// one component whatever its current oblique part.
TEST(VarianceComponents, AnObliquePartLeftOutIsReportedAndStaysOut) {
  OneGroup g = SolvedWithOneGroup();
  ASSERT_TRUE(g.solved.usable);
  const CellProblem& cp = *g.solved.problem;
  const NoiseModel declared = NoiseModel::Declared(cp.cell());
  NoiseModel noise = g.solved.noise;
  noise.obliquity = true;
  noise.cameras[0].oblique_px = 0.3 * noise.cameras[0].image_px;  // the data have none
  const NoiseModel oblique = noise;
  BuiltProblem built = BuildProblem(cp, g.solved.options, noise, &g.values, g.solved.dropped);
  const NormalEquations normal(cp, &built, &g.values, 1e-9, 1);
  const VarianceStep step =
      EstimateVarianceComponents(built, normal, declared, VarianceOptions(), {}, &noise);
  ASSERT_EQ(step.estimates.size(), 1u);
  EXPECT_EQ(step.estimates[0].oblique_px, 0.0);
  EXPECT_EQ(noise.cameras[0].oblique_px, 0.0);
  ASSERT_EQ(step.oblique_dropped.size(), 1u);
  EXPECT_EQ(step.oblique_dropped[0], step.estimates[0].name);
  // Absent and not allowed: nothing to report, and no oblique part even where one would be proposed.
  NoiseModel again = noise;
  VarianceStepOptions out;
  out.without_oblique = {step.estimates[0].name};
  const VarianceStep next =
      EstimateVarianceComponents(built, normal, declared, VarianceOptions(), out, &again);
  EXPECT_TRUE(next.oblique_dropped.empty());
  EXPECT_EQ(again.cameras[0].oblique_px, 0.0);
  // Present but not allowed: set to zero, the base taking the whole variance (not reported: already out).
  NoiseModel present = oblique;
  const VarianceStep forced =
      EstimateVarianceComponents(built, normal, declared, VarianceOptions(), out, &present);
  EXPECT_TRUE(forced.oblique_dropped.empty());
  EXPECT_EQ(present.cameras[0].oblique_px, 0.0);
  EXPECT_NEAR(forced.estimates[0].estimated, step.estimates[0].estimated, 0.02 * step.estimates[0].estimated);
}

}  // namespace
}  // namespace cellcal
