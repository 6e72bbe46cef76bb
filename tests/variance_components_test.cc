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
      EstimateVarianceComponents(g.built, normal, declared, VarianceOptions(), {{1}, true}, &held_noise);
  ASSERT_EQ(held.estimates.size(), 1u);
  EXPECT_NEAR(held.estimates[0].estimated, e.estimated, 1e-12);
  EXPECT_EQ(held.estimates[0].used, declared_px);
  EXPECT_TRUE(held.estimates[0].agrees_with_declared);
  EXPECT_EQ(held_noise.cameras[0].image_px, declared_px);
  EXPECT_EQ(held.max_change_in_sigmas, 0.0);
}

}  // namespace
}  // namespace cellcal
