// Jacobians of every residual type checked against numeric differentiation with Ceres' GradientChecker
// (through the pose manifold), and the reprojection residual checked against the one projection function.
#include "problems/residuals.h"

#include <ceres/gradient_checker.h>
#include <ceres/manifold.h>
#include <ceres/product_manifold.h>
#include <gtest/gtest.h>

#include <random>

namespace cellcal {
namespace {

using PoseManifold = ceres::ProductManifold<ceres::QuaternionManifold, ceres::EuclideanManifold<3>>;

Pose RandomPose(std::mt19937* rng, double t_scale) {
  std::normal_distribution<double> n(0, 1);
  return Pose(QuaternionFromRotationVector(Eigen::Vector3d(n(*rng), n(*rng), n(*rng)) * 0.5),
              Eigen::Vector3d(n(*rng), n(*rng), n(*rng)) * t_scale);
}

CameraIntrinsics TestCamera() {
  CameraIntrinsics in;
  in.width_px = 640, in.height_px = 480, in.fx_px = 595.5, in.fy_px = 596.4, in.cx_px = 310.6,
  in.cy_px = 236.4;
  in.distortion = {-0.42, 0.17, 0.0027, 0.0002, 0.01};
  return in;
}

// Checks one cost function at the given blocks; the camera looks at the points, so projections are valid.
void Check(ceres::CostFunction* cost, std::vector<PoseBlock> blocks) {
  std::unique_ptr<ceres::CostFunction> owned(cost);
  PoseManifold manifold;
  std::vector<const ceres::Manifold*> manifolds(blocks.size(), &manifold);
  ceres::NumericDiffOptions numeric;
  // The checker differentiates in the ambient space by Ridders' method; its default first step (1 %) takes
  // the quaternion far off the unit sphere, where a unit-quaternion rotation is no rotation. Start closer.
  numeric.ridders_relative_initial_step_size = 1e-4;
  ceres::GradientChecker checker(cost, &manifolds, numeric);
  std::vector<const double*> params;
  for (auto& b : blocks) params.push_back(b.data());
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(params.data(), 1e-6, &results)) << results.error_log;
  EXPECT_LT(results.maximum_relative_error, 1e-6);
}

template <int kC, int kT>
void CheckReprojection(uint32_t seed) {
  std::mt19937 rng(seed);
  // Build chains whose composition puts the target 0.5 m in front of the camera.
  const Pose camera_from_target(QuaternionFromRotationVector({2.8, 0.2, -0.3}),
                                Eigen::Vector3d(0.02, -0.03, 0.5));
  const Pose world_from_mount_c = RandomPose(&rng, 0.5), mount_from_camera = RandomPose(&rng, 0.1);
  const Pose world_from_camera = kC == 1 ? RandomPose(&rng, 1.0) : world_from_mount_c * mount_from_camera;
  const Pose world_from_target = world_from_camera * camera_from_target;
  const Pose world_from_mount_t = RandomPose(&rng, 0.8);
  std::vector<PoseBlock> blocks;
  if (kC == 1)
    blocks.push_back(ToBlock(world_from_camera));
  else
    blocks.push_back(ToBlock(world_from_mount_c)), blocks.push_back(ToBlock(mount_from_camera));
  if (kT == 1)
    blocks.push_back(ToBlock(world_from_target));
  else
    blocks.push_back(ToBlock(world_from_mount_t)),
        blocks.push_back(ToBlock(world_from_mount_t.Inverse() * world_from_target));
  std::vector<Eigen::Vector3d> pts = {
      {-0.025, 0.025, 0}, {0.025, 0.025, 0}, {0.025, -0.025, 0}, {-0.025, -0.025, 0}, {0.01, 0.0, 0.02}};
  std::vector<Eigen::Vector2d> uv;
  for (const auto& p : pts) {
    Eigen::Vector2d q;
    ASSERT_TRUE(Project(TestCamera(), camera_from_target * p, &q));
    uv.push_back(q + Eigen::Vector2d(0.3, -0.2));
  }
  auto* cost = ReprojectionResidual<kC, kT>::Create(TestCamera(), 0.5, pts, uv);
  // The residual is (projection - observation) / sigma: here exactly (-0.3, 0.2) / 0.5 per point.
  std::vector<const double*> params;
  for (auto& b : blocks) params.push_back(b.data());
  std::vector<double> r(2 * pts.size());
  ASSERT_TRUE(cost->Evaluate(params.data(), r.data(), nullptr));
  for (size_t k = 0; k < pts.size(); ++k) {
    EXPECT_NEAR(r[2 * k], -0.6, 1e-9);
    EXPECT_NEAR(r[2 * k + 1], 0.4, 1e-9);
  }
  Check(cost, blocks);
}

TEST(Residuals, ReprojectionGlobalCameraWorldTarget) { CheckReprojection<1, 1>(1); }
TEST(Residuals, ReprojectionGlobalCameraMountedTarget) { CheckReprojection<1, 2>(2); }
TEST(Residuals, ReprojectionArmCameraWorldTarget) { CheckReprojection<2, 1>(3); }
TEST(Residuals, ReprojectionArmCameraMountedTarget) { CheckReprojection<2, 2>(4); }

TEST(Residuals, PosePrior) {
  std::mt19937 rng(5);
  const Pose measured = RandomPose(&rng, 1.0);
  Vector6d e;
  e << 0.002, -0.001, 0.003, 0.0004, -0.0002, 0.0001;
  const Pose estimate = measured * ExpPose(e);
  auto* cost = PosePriorResidual::Create(measured, 1e-4, 1e-3);
  const PoseBlock b = ToBlock(estimate);
  const double* params[1] = {b.data()};
  double r[6];
  ASSERT_TRUE(cost->Evaluate(params, r, nullptr));
  // Whitened: rotation vector / 1e-3 rad, translation / 1e-4 m.
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r[i], e[i] / 1e-3, 1e-6);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r[3 + i], e[3 + i] / 1e-4, 1e-6);
  Check(cost, {b});
}

}  // namespace
}  // namespace cellcal
