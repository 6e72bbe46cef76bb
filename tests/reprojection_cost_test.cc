// The analytic reprojection cost against its reference: for every variant (arm or fixed camera, target on a
// mount or in the world, intrinsics refined or not) and every distortion model, its residuals and Jacobians
// equal automatic differentiation of the templated ReprojectionResidual; with a per-point robust loss its
// cost is the per-point blocks' cost and its Jacobian matches numeric differentiation; and a robust solve
// with one block per view finds the same estimate as one with a Ceres loss on a block per point.
#include "problems/reprojection_cost.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "problems/pose_block.h"
#include "problems/residuals.h"
#include "problems/simulation/simulator.h"
#include "solver/initialize.h"
#include "solver/problem_builder.h"

namespace cellcal {
namespace {

Pose RandomPose(std::mt19937* rng, double t_scale) {
  std::normal_distribution<double> n(0, 1);
  const double a = n(*rng), b = n(*rng), c = n(*rng);
  const double x = n(*rng), y = n(*rng), z = n(*rng);
  return Pose(QuaternionFromRotationVector(Eigen::Vector3d(a, b, c) * 0.5),
              Eigen::Vector3d(x, y, z) * t_scale);
}

CameraIntrinsics Camera(int num_distortion) {
  CameraIntrinsics in;
  in.width_px = 640, in.height_px = 480, in.fx_px = 595.5, in.fy_px = 596.4, in.cx_px = 310.6,
  in.cy_px = 236.4;
  const std::vector<double> all = {-0.42, 0.17,  0.0027, 0.0002, 0.01,   0.02, -0.03,
                                   0.015, 0.001, -0.002, 0.0015, 0.0007, 0.01, -0.02};
  in.distortion.assign(all.begin(), all.begin() + num_distortion);
  return in;
}

struct Case {
  std::vector<std::vector<double>> blocks;
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> pixels;
  std::vector<double> sigmas;
};

// Blocks whose chain puts the target about 0.5 m in front of the camera, quaternions scaled off the unit
// sphere by `off_unit` (both forms must be exact in the ambient block, where Ceres differentiates), points
// with errors of a few pixels, one far outlier and one behind the camera.
Case MakeCase(int kc, int kt, bool intrinsics, int num_distortion, uint32_t seed, double off_unit) {
  std::mt19937 rng(seed);
  Case c;
  const Pose camera_from_target(QuaternionFromRotationVector({2.8, 0.2, -0.3}),
                                Eigen::Vector3d(0.02, -0.03, 0.5));
  const Pose world_from_mount_c = RandomPose(&rng, 0.5);
  const Pose mount_from_camera = RandomPose(&rng, 0.1);
  const Pose single_camera = RandomPose(&rng, 1.0);
  const Pose world_from_camera = kc == 1 ? single_camera : world_from_mount_c * mount_from_camera;
  const Pose world_from_target = world_from_camera * camera_from_target;
  const Pose world_from_mount_t = RandomPose(&rng, 0.8);
  auto push = [&](const Pose& p) {
    PoseBlock b = ToBlock(p);
    for (int i = 0; i < 4; ++i) b[i] *= off_unit;
    c.blocks.emplace_back(b.begin(), b.end());
  };
  if (kc == 1) {
    push(world_from_camera);
  } else {
    push(world_from_mount_c), push(mount_from_camera);
  }
  if (kt == 1) {
    push(world_from_target);
  } else {
    push(world_from_mount_t), push(world_from_mount_t.Inverse() * world_from_target);
  }
  const CameraIntrinsics in = Camera(num_distortion);
  if (intrinsics) {
    std::vector<double> v(kIntrinsicsBlockSize, 0.0);
    v[0] = in.fx_px, v[1] = in.fy_px, v[2] = in.cx_px, v[3] = in.cy_px;
    for (size_t i = 0; i < in.distortion.size(); ++i) v[4 + i] = in.distortion[i];
    c.blocks.push_back(v);
  }
  std::uniform_real_distribution<double> u(-0.06, 0.06), e(-3, 3);
  for (int k = 0; k < 12; ++k) {
    const double px = u(rng), py = u(rng), pz = 0.2 * u(rng);
    c.points.emplace_back(px, py, pz);
    Eigen::Vector2d q;
    if (!Project(in, camera_from_target * c.points.back(), &q)) q = Eigen::Vector2d(300, 200);
    const double ex = e(rng), ey = e(rng);
    c.pixels.push_back(q + Eigen::Vector2d(ex, ey));
    c.sigmas.push_back(0.4 + 0.05 * k);
  }
  c.pixels[3] += Eigen::Vector2d(60, -45);                                         // an outlier
  c.points.push_back(camera_from_target.Inverse() * Eigen::Vector3d(0, 0, -0.2));  // behind the camera
  c.pixels.emplace_back(310, 240);
  c.sigmas.push_back(0.5);
  return c;
}

std::vector<const double*> Pointers(const Case& c) {
  std::vector<const double*> p;
  for (const auto& b : c.blocks) p.push_back(b.data());
  return p;
}

// Residuals and row-major Jacobians of a cost function at the case's blocks.
struct Evaluated {
  std::vector<double> residuals;
  std::vector<std::vector<double>> jacobians;
};
Evaluated EvaluateCost(const ceres::CostFunction& cost, const Case& c) {
  Evaluated out;
  out.residuals.resize(cost.num_residuals());
  std::vector<double*> j;
  for (size_t b = 0; b < c.blocks.size(); ++b) {
    out.jacobians.emplace_back(cost.num_residuals() * c.blocks[b].size(), -7.0);
  }
  for (auto& v : out.jacobians) j.push_back(v.data());
  EXPECT_TRUE(cost.Evaluate(Pointers(c).data(), out.residuals.data(), j.data()));
  return out;
}

class EveryVariant : public ::testing::TestWithParam<std::tuple<int, int, bool, int>> {};

TEST_P(EveryVariant, AnalyticEqualsAutomaticDifferentiation) {
  const auto [kc, kt, intrinsics, nd] = GetParam();
  for (const double off_unit : {1.0, 1.03}) {
    const Case c = MakeCase(kc, kt, intrinsics, nd, 7 * kc + 3 * kt + nd + (intrinsics ? 100 : 0), off_unit);
    const CameraIntrinsics in = Camera(nd);
    std::unique_ptr<ceres::CostFunction> reference(
        CreateReprojectionCost(kc, kt, intrinsics, in, c.sigmas, c.points, c.pixels));
    const ReprojectionCost analytic(kc, kt, intrinsics, in, c.sigmas, c.points, c.pixels);
    ASSERT_EQ(analytic.num_residuals(), reference->num_residuals());
    ASSERT_EQ(analytic.parameter_block_sizes(), reference->parameter_block_sizes());
    const Evaluated a = EvaluateCost(analytic, c), r = EvaluateCost(*reference, c);
    for (size_t i = 0; i < r.residuals.size(); ++i)
      EXPECT_NEAR(a.residuals[i], r.residuals[i], 1e-9 * std::max(1.0, std::abs(r.residuals[i]))) << i;
    for (size_t b = 0; b < r.jacobians.size(); ++b) {
      double scale = 0;
      for (double v : r.jacobians[b]) scale = std::max(scale, std::abs(v));
      ASSERT_GT(scale, 0) << "block " << b << " has no derivative at all";
      for (size_t i = 0; i < r.jacobians[b].size(); ++i)
        EXPECT_NEAR(a.jacobians[b][i], r.jacobians[b][i], 1e-10 * scale + 1e-9 * std::abs(r.jacobians[b][i]))
            << "block " << b << " entry " << i << " (row " << i / c.blocks[b].size() << ") off unit "
            << off_unit;
    }
    // Residuals alone (no Jacobians asked) are the same numbers.
    std::vector<double> only(analytic.num_residuals());
    ASSERT_TRUE(analytic.Evaluate(Pointers(c).data(), only.data(), nullptr));
    EXPECT_EQ(only, a.residuals);
  }
}

INSTANTIATE_TEST_SUITE_P(CamerasTargetsIntrinsicsDistortion,
                         EveryVariant,
                         ::testing::Combine(::testing::Values(1, 2),
                                            ::testing::Values(1, 2),
                                            ::testing::Bool(),
                                            ::testing::Values(0, 4, 5, 8, 12, 14)));

// The cost's Jacobians at `c` (evaluated in `a`) against central differences in every ambient value of every
// block; `fine` (block, value) gets a step 1000 times smaller.
void ExpectCentralDifferences(const ceres::CostFunction& cost,
                              const Case& c,
                              const Evaluated& a,
                              std::pair<size_t, size_t> fine) {
  for (size_t b = 0; b < c.blocks.size(); ++b)
    for (size_t j = 0; j < c.blocks[b].size(); ++j) {
      const double h = (std::make_pair(b, j) == fine ? 1e-9 : 1e-6) * std::max(1.0, std::abs(c.blocks[b][j]));
      Case up = c, down = c;
      up.blocks[b][j] += h, down.blocks[b][j] -= h;
      std::vector<double> ru(cost.num_residuals()), rd(cost.num_residuals());
      ASSERT_TRUE(cost.Evaluate(Pointers(up).data(), ru.data(), nullptr));
      ASSERT_TRUE(cost.Evaluate(Pointers(down).data(), rd.data(), nullptr));
      for (int r = 0; r < cost.num_residuals(); ++r) {
        const double numeric = (ru[r] - rd[r]) / (2 * h);
        EXPECT_NEAR(a.jacobians[b][r * c.blocks[b].size() + j], numeric,
                    1e-4 * std::max(1.0, std::abs(numeric)))
            << "block " << b << " value " << j << " row " << r;
      }
    }
}

// A view's own effect, one more pose block after the chain: its value is the chain's with the effect
// composed about the points' centroid in the target frame (the reference with world_from_target * centre *
// effect * centre^-1), and its Jacobians in every block match central differences.
TEST(ViewEffect, IsComposedInTheCameraFrameWithExactJacobians) {
  for (const int kc : {1, 2}) {
    Case c = MakeCase(kc, 1, true, 5, 40 + kc, 1.0);
    const CameraIntrinsics in = Camera(5);
    const Pose effect(QuaternionFromRotationVector({0.004, -0.003, 0.002}),
                      Eigen::Vector3d(0.002, 0.001, -0.003));
    const PoseBlock e = ToBlock(effect);
    Case with = c;
    with.blocks.insert(with.blocks.begin() + kc + 1, std::vector<double>(e.begin(), e.end()));
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : c.points) centroid += p / static_cast<double>(c.points.size());
    const ReprojectionCost analytic(kc, 1, true, in, c.sigmas, c.points, c.pixels, nullptr, &centroid);
    ASSERT_EQ(analytic.parameter_block_sizes().size(), with.blocks.size());
    const Evaluated a = EvaluateCost(analytic, with);
    // The reference: world_from_target' = world_from_target * centre * effect * centre^-1.
    const Pose centre(Eigen::Quaterniond::Identity(), centroid);
    const std::vector<double>& t0 = c.blocks[kc];
    const Pose world_from_target(Eigen::Quaterniond(t0[0], t0[1], t0[2], t0[3]),
                                 Eigen::Vector3d(t0[4], t0[5], t0[6]));
    Case moved = c;
    const PoseBlock t = ToBlock(world_from_target * centre * effect * centre.Inverse());
    moved.blocks[kc].assign(t.begin(), t.end());
    const ReprojectionCost plain(kc, 1, true, in, c.sigmas, c.points, c.pixels);
    const Evaluated p = EvaluateCost(plain, moved);
    for (size_t i = 0; i < p.residuals.size(); ++i) EXPECT_NEAR(a.residuals[i], p.residuals[i], 1e-8) << i;
    ExpectCentralDifferences(analytic, with, a, {});
  }
}

// A camera's clock, a 2-value block (offset dt, line time) after the chain (and before a view's effect): its
// value is the chain's with the target moved along its motion by t, world_from_target * Exp(t twist + t^2 / 2
// rate), t = dt for the whole view, or dt + line time * the point's observed row with a rolling shutter; its
// Jacobians in every block match central differences.
TEST(ClockOffset, MovesTheTargetAlongItsMotionWithExactJacobians) {
  for (const bool effect : {false, true})
    for (const bool rolling : {false, true}) {
      const Case c = MakeCase(1, 1, true, 5, 60 + effect + 2 * rolling, 1.0);
      const CameraIntrinsics in = Camera(5);
      TargetMotion motion;
      motion.twist << 0.4, -0.7, 0.2, 0.3, 0.1, -0.25;  // rad/s, m/s
      motion.rate << -0.3, 0.5, 0.8, 0.2, -0.4, 0.1;    // rad/s^2, m/s^2
      const double dt = 0.03, line_time = 4e-5;
      Case with = c;
      with.blocks.insert(with.blocks.begin() + 2, std::vector<double>{dt, line_time});
      if (effect) {
        const PoseBlock e = ToBlock(Pose::Identity());
        with.blocks.insert(with.blocks.begin() + 3, std::vector<double>(e.begin(), e.end()));
      }
      const Eigen::Vector3d centre(0.01, -0.02, 0.0);
      const ReprojectionCost analytic(1, 1, true, in, c.sigmas, c.points, c.pixels, nullptr,
                                      effect ? &centre : nullptr, &motion, rolling);
      ASSERT_EQ(analytic.parameter_block_sizes().size(), with.blocks.size());
      EXPECT_EQ(analytic.parameter_block_sizes()[2], 2);
      const Evaluated a = EvaluateCost(analytic, with);
      const std::vector<double>& t0 = c.blocks[1];
      const Pose world_from_target(Eigen::Quaterniond(t0[0], t0[1], t0[2], t0[3]),
                                   Eigen::Vector3d(t0[4], t0[5], t0[6]));
      for (size_t k = 0; k < c.points.size(); ++k) {
        const double t = dt + (rolling ? line_time * (c.pixels[k].y() - 0.5 * in.height_px) : 0.0);
        Case moved = c;
        const PoseBlock b =
            ToBlock(world_from_target * ExpPose(t * motion.twist + 0.5 * t * t * motion.rate));
        moved.blocks[1].assign(b.begin(), b.end());
        const ReprojectionCost plain(1, 1, true, in, {c.sigmas[k]}, {c.points[k]}, {c.pixels[k]});
        std::vector<double> r(2);
        ASSERT_TRUE(plain.Evaluate(Pointers(moved).data(), r.data(), nullptr));
        EXPECT_NEAR(a.residuals[2 * k], r[0], 1e-8) << k;
        EXPECT_NEAR(a.residuals[2 * k + 1], r[1], 1e-8) << k;
      }
      ExpectCentralDifferences(analytic, with, a, {2, 1});  // the line time: rows of hundreds of px
    }
}

// Robust: three rows per point, the cost the per-point loss's, its gradient exact (against central
// differences of that cost) and its model J^T J Ceres' for a loss on each point: sum of rho'(s_i) J_i^T J_i
// with J_i the plain residual's Jacobian (itself checked against automatic differentiation above).
TEST(RobustPerPoint, CostGradientAndModelAreThoseOfALossOnEachPoint) {
  for (const int kc : {1, 2})
    for (const bool intrinsics : {false, true}) {
      const Case c = MakeCase(kc, 2, intrinsics, 5, 11 + kc, 1.0);
      const CameraIntrinsics in = Camera(5);
      auto loss = std::make_shared<ceres::CauchyLoss>(2.0);
      const ReprojectionCost robust(kc, 2, intrinsics, in, c.sigmas, c.points, c.pixels, loss);
      const ReprojectionCost plain(kc, 2, intrinsics, in, c.sigmas, c.points, c.pixels);
      const size_t n = c.points.size();
      ASSERT_EQ(robust.num_residuals(), static_cast<int>(3 * n));
      const Evaluated er = EvaluateCost(robust, c), ep = EvaluateCost(plain, c);
      auto cost_at = [&](const Case& at) {
        std::vector<double> e(plain.num_residuals());
        EXPECT_TRUE(plain.Evaluate(Pointers(at).data(), e.data(), nullptr));
        double total = 0;
        for (size_t k = 0; k < n; ++k) {
          double rho[3];
          loss->Evaluate(e[2 * k] * e[2 * k] + e[2 * k + 1] * e[2 * k + 1], rho);
          total += 0.5 * rho[0];
        }
        return total;
      };
      double cost = 0;
      for (double v : er.residuals) cost += 0.5 * v * v;
      EXPECT_NEAR(cost, cost_at(c), 1e-12 * cost);
      std::vector<double> weight(n);  // rho'(s_k)
      for (size_t k = 0; k < n; ++k) {
        double rho[3];
        loss->Evaluate(
            ep.residuals[2 * k] * ep.residuals[2 * k] + ep.residuals[2 * k + 1] * ep.residuals[2 * k + 1],
            rho);
        weight[k] = rho[1];
        EXPECT_EQ(er.residuals[3 * k + 2], 0.0);
      }
      // The outlier's pull is bounded: its residual is far below its raw error.
      EXPECT_LT(std::hypot(er.residuals[9], er.residuals[10]),
                0.1 * std::hypot(ep.residuals[6], ep.residuals[7]));
      for (size_t b = 0; b < c.blocks.size(); ++b) {
        const int m = static_cast<int>(c.blocks[b].size());
        using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
        const Eigen::Map<const RowMajor> jr(er.jacobians[b].data(), 3 * n, m);
        const Eigen::Map<const RowMajor> jp(ep.jacobians[b].data(), 2 * n, m);
        const Eigen::Map<const Eigen::VectorXd> r(er.residuals.data(), 3 * n);
        const Eigen::VectorXd gradient = jr.transpose() * r;
        Eigen::MatrixXd model = Eigen::MatrixXd::Zero(m, m);
        for (size_t k = 0; k < n; ++k) {
          const Eigen::MatrixXd jk = jp.middleRows(2 * k, 2);
          model += weight[k] * jk.transpose() * jk;
        }
        const Eigen::MatrixXd jtj = jr.transpose() * jr;
        EXPECT_LT((jtj - model).cwiseAbs().maxCoeff(), 1e-9 * model.cwiseAbs().maxCoeff()) << "block " << b;
        for (int i = 0; i < m; ++i) {
          const double h = 1e-8 * std::max(1.0, std::abs(c.blocks[b][i]));
          Case up = c, down = c;
          up.blocks[b][i] += h, down.blocks[b][i] -= h;
          const double numeric = (cost_at(up) - cost_at(down)) / (2 * h);
          EXPECT_NEAR(gradient[i], numeric, 1e-5 * std::max(1.0, std::abs(numeric)))
              << "block " << b << " parameter " << i;
        }
      }
    }
}

TEST(RobustPerPoint, OneBlockPerViewFindsTheEstimateOfOneBlockPerPoint) {
  SimulationOverrides so;
  so.outliers = 0.03;
  const Simulation sim = Simulate("paper_cell", 3, so);
  const auto cp = CellProblem::Make(sim.dataset);
  const Initialization init = Initialize(*cp, std::vector<char>(cp->num_observations(), 0));
  ASSERT_TRUE(init.undetermined.empty());
  SolveOptions opt;
  opt.loss = SolveOptions::Loss::kCauchy;
  opt.loss_scale = 2.0;
  opt.loss_scale_unit = SolveOptions::LossScaleUnit::kSigmas;
  const NoiseModel noise = NoiseModel::Declared(cp->cell());
  const std::vector<char> none(cp->num_observations(), 0);
  std::vector<std::vector<Pose>> found;
  std::vector<size_t> blocks;
  for (const BuildPurpose purpose : {BuildPurpose::kSolve, BuildPurpose::kAnalysis}) {
    ParameterTable values = RegisterUnknowns(*cp, opt, init.Poses(), DeclaredIntrinsics(cp->cell()));
    BuiltProblem built = BuildProblem(*cp, opt, noise, &values, none, purpose);
    blocks.push_back(built.blocks.size());
    ceres::Solver::Options o;
    o.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    o.function_tolerance = o.parameter_tolerance = 1e-15;
    o.gradient_tolerance = 1e-16;
    o.max_num_iterations = 500;
    ceres::Solver::Summary summary;
    ceres::Solve(o, built.problem.get(), &summary);
    ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
    found.push_back(values.Poses());
  }
  EXPECT_LT(blocks[0] * 2, blocks[1]) << "one block per view should be far fewer blocks";
  // The same minimum: every frame within 1e-7 m and 1e-7 rad (its sigma is about 1e-4).
  for (size_t f = 0; f < found[0].size(); ++f) {
    EXPECT_LT((found[0][f].translation - found[1][f].translation).norm(), 1e-7) << f;
    EXPECT_LT(RotationAngle(found[0][f].rotation.conjugate() * found[1][f].rotation), 1e-7) << f;
  }
}

}  // namespace
}  // namespace cellcal
