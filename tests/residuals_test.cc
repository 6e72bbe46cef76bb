// Jacobians of every residual variant checked against numeric differentiation with Ceres' GradientChecker
// (through the manifolds the solver uses), every residual's value checked against what it must be, and the
// manifolds checked for their invariants (Ceres' manifold_test_utils).
#include "problems/residuals.h"

#include <ceres/gradient_checker.h>
#include <ceres/manifold_test_utils.h>
#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "problems/manifolds.h"

namespace cellcal {
namespace {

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

std::vector<int> HeldBeyondModel(const CameraIntrinsics& in) {
  std::vector<int> held;
  for (int i = 4 + static_cast<int>(in.distortion.size()); i < kIntrinsicsBlockSize; ++i) held.push_back(i);
  return held;
}

// Checks one cost function at the given blocks (7-double poses, then optionally an 18-double intrinsics
// block).
void Check(ceres::CostFunction* cost,
           std::vector<std::vector<double>> blocks,
           const PoseFreedom& freedom = {}) {
  std::unique_ptr<ceres::CostFunction> owned(cost);
  std::unique_ptr<ceres::Manifold> pose_manifold(NewPoseManifold(freedom));
  IntrinsicsManifold intrinsics_manifold(HeldBeyondModel(TestCamera()), false, 1.0);
  std::vector<const ceres::Manifold*> manifolds;
  for (const auto& b : blocks)
    manifolds.push_back(b.size() == kPoseBlockSize
                            ? pose_manifold.get()
                            : static_cast<const ceres::Manifold*>(&intrinsics_manifold));
  ceres::NumericDiffOptions numeric;
  // The checker differentiates in the ambient space by Ridders' method; its default first step (1 %) takes
  // the quaternion far off the unit sphere, where a unit-quaternion rotation is no rotation. Start closer.
  numeric.ridders_relative_initial_step_size = 1e-4;
  ceres::GradientChecker checker(cost, &manifolds, numeric);
  std::vector<const double*> params;
  for (auto& b : blocks) params.push_back(b.data());
  ceres::GradientChecker::ProbeResults results;
  checker.Probe(params.data(), 1e-6, &results);
  ASSERT_TRUE(results.return_value) << "the cost function failed to evaluate";
  // Relative agreement, with a floor for entries that are themselves tiny (a distortion coefficient's effect
  // on a point near the image centre), where numeric differentiation has only its own round-off to offer.
  for (size_t b = 0; b < results.local_jacobians.size(); ++b) {
    const Eigen::MatrixXd& user = results.local_jacobians[b];
    const Eigen::MatrixXd& numeric_j = results.local_numeric_jacobians[b];
    const double scale = std::max(1.0, numeric_j.cwiseAbs().maxCoeff());
    for (int r = 0; r < user.rows(); ++r)
      for (int c = 0; c < user.cols(); ++c)
        EXPECT_NEAR(user(r, c), numeric_j(r, c), 1e-6 * std::abs(numeric_j(r, c)) + 1e-9 * scale)
            << "block " << b << " row " << r << " column " << c;
  }
}

std::vector<double> Block(const Pose& p) {
  const PoseBlock b = ToBlock(p);
  return std::vector<double>(b.begin(), b.end());
}

std::vector<double> IntrinsicsValues(const CameraIntrinsics& in) {
  std::vector<double> v(kIntrinsicsBlockSize, 0.0);
  v[0] = in.fx_px, v[1] = in.fy_px, v[2] = in.cx_px, v[3] = in.cy_px;
  for (size_t i = 0; i < in.distortion.size(); ++i) v[4 + i] = in.distortion[i];
  return v;
}

// Chains whose composition puts the target 0.5 m in front of the camera; the residual must be the chosen
// pixel offset over sigma, and its Jacobian must match numeric differentiation.
template <int kC, int kT, bool kI>
void CheckReprojection(uint32_t seed) {
  std::mt19937 rng(seed);
  const Pose camera_from_target(QuaternionFromRotationVector({2.8, 0.2, -0.3}),
                                Eigen::Vector3d(0.02, -0.03, 0.5));
  const Pose world_from_mount_c = RandomPose(&rng, 0.5), mount_from_camera = RandomPose(&rng, 0.1);
  const Pose world_from_camera = kC == 1 ? RandomPose(&rng, 1.0) : world_from_mount_c * mount_from_camera;
  const Pose world_from_target = world_from_camera * camera_from_target;
  const Pose world_from_mount_t = RandomPose(&rng, 0.8);
  std::vector<std::vector<double>> blocks;
  if (kC == 1) {
    blocks.push_back(Block(world_from_camera));
  } else {
    blocks.push_back(Block(world_from_mount_c));
    blocks.push_back(Block(mount_from_camera));
  }
  if (kT == 1) {
    blocks.push_back(Block(world_from_target));
  } else {
    blocks.push_back(Block(world_from_mount_t));
    blocks.push_back(Block(world_from_mount_t.Inverse() * world_from_target));
  }
  if (kI) blocks.push_back(IntrinsicsValues(TestCamera()));
  std::vector<Eigen::Vector3d> pts = {
      {-0.025, 0.025, 0}, {0.025, 0.025, 0}, {0.025, -0.025, 0}, {-0.025, -0.025, 0}, {0.01, 0.0, 0.02}};
  std::vector<Eigen::Vector2d> uv;
  for (const auto& p : pts) {
    Eigen::Vector2d q;
    ASSERT_TRUE(Project(TestCamera(), camera_from_target * p, &q));
    uv.push_back(q + Eigen::Vector2d(0.3, -0.2));
  }
  // The runtime choice of variant, as the problem builder makes it.
  ceres::CostFunction* cost =
      CreateReprojectionCost(kC, kT, kI, TestCamera(), std::vector<double>(pts.size(), 0.5), pts, uv);
  ASSERT_EQ(cost->parameter_block_sizes().size(), static_cast<size_t>(kC + kT + (kI ? 1 : 0)));
  std::vector<const double*> params;
  for (auto& b : blocks) params.push_back(b.data());
  std::vector<double> r(2 * pts.size());
  ASSERT_TRUE(cost->Evaluate(params.data(), r.data(), nullptr));
  // (projection - observation) / sigma: exactly (-0.3, 0.2) / 0.5 per point.
  for (size_t k = 0; k < pts.size(); ++k) {
    EXPECT_NEAR(r[2 * k], -0.6, 1e-9);
    EXPECT_NEAR(r[2 * k + 1], 0.4, 1e-9);
  }
  Check(cost, blocks);
}

TEST(Residuals, ReprojectionGlobalCameraWorldTarget) { CheckReprojection<1, 1, false>(1); }
TEST(Residuals, ReprojectionGlobalCameraMountedTarget) { CheckReprojection<1, 2, false>(2); }
TEST(Residuals, ReprojectionArmCameraWorldTarget) { CheckReprojection<2, 1, false>(3); }
TEST(Residuals, ReprojectionArmCameraMountedTarget) { CheckReprojection<2, 2, false>(4); }
TEST(Residuals, ReprojectionGlobalCameraWorldTargetIntrinsics) { CheckReprojection<1, 1, true>(5); }
TEST(Residuals, ReprojectionGlobalCameraMountedTargetIntrinsics) { CheckReprojection<1, 2, true>(6); }
TEST(Residuals, ReprojectionArmCameraWorldTargetIntrinsics) { CheckReprojection<2, 1, true>(7); }
TEST(Residuals, ReprojectionArmCameraMountedTargetIntrinsics) { CheckReprojection<2, 2, true>(8); }

TEST(Residuals, PointBehindTheCameraContributesNothing) {
  const Pose camera_from_target(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, -0.5));
  std::unique_ptr<ceres::CostFunction> cost(CreateReprojectionCost(
      1, 1, false, TestCamera(), {0.5}, {Eigen::Vector3d::Zero()}, {Eigen::Vector2d(320, 240)}));
  // world_from_camera = identity, world_from_target = camera_from_target: the point is 0.5 m behind.
  const std::vector<double> a = Block(Pose::Identity()), b = Block(camera_from_target);
  const double* params[2] = {a.data(), b.data()};
  double r[2] = {1, 1};
  double ja[14], jb[14];
  double* jacobians[2] = {ja, jb};
  ASSERT_TRUE(cost->Evaluate(params, r, jacobians));
  EXPECT_EQ(r[0], 0.0);
  EXPECT_EQ(r[1], 0.0);
  for (double v : ja) EXPECT_EQ(v, 0.0);
}

TEST(Residuals, PosePriorPerAxis) {
  std::mt19937 rng(5);
  const Pose measured = RandomPose(&rng, 1.0);
  Vector6d e;
  e << 0.002, -0.001, 0.003, 0.0004, -0.0002, 0.0001;
  const Pose estimate = measured * ExpPose(e);
  ceres::CostFunction* cost =
      PosePriorResidual::Create(measured, WhiteningOf(DiagonalPoseCovariance(1e-3, 1e-4)));
  ASSERT_EQ(cost->num_residuals(), 6);
  const std::vector<double> b = Block(estimate);
  const double* params[1] = {b.data()};
  double r[6];
  ASSERT_TRUE(cost->Evaluate(params, r, nullptr));
  // Whitened: rotation vector / 1e-3 rad, translation / 1e-4 m.
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r[i], e[i] / 1e-3, 1e-6);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r[3 + i], e[3 + i] / 1e-4, 1e-6);
  Check(cost, {b});
}

TEST(Residuals, PosePriorFullCovariance) {
  std::mt19937 rng(6);
  const Pose measured = RandomPose(&rng, 1.0);
  Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Random();
  const Matrix6d covariance = 1e-6 * (a * a.transpose() + Matrix6d::Identity());
  Vector6d e;
  e << 0.002, -0.001, 0.003, 0.0004, -0.0002, 0.0001;
  ceres::CostFunction* cost = PosePriorResidual::Create(measured, WhiteningOf(covariance));
  const std::vector<double> b = Block(measured * ExpPose(e));
  const double* params[1] = {b.data()};
  Vector6d r;
  ASSERT_TRUE(cost->Evaluate(params, r.data(), nullptr));
  // |r|^2 is the Mahalanobis distance of the error.
  EXPECT_NEAR(r.squaredNorm(), e.dot(covariance.ldlt().solve(e)), 1e-6 * r.squaredNorm());
  Check(cost, {b});
}

TEST(Residuals, PosePriorOnTheFreeComponentsOnly) {
  // An exact robot rotation: no rotation residual, the manifold holds the rotation.
  std::mt19937 rng(7);
  const Pose measured = RandomPose(&rng, 1.0);
  const Matrix6d covariance = DiagonalPoseCovariance(0.0, 1e-4);
  const PoseFreedom freedom = FreedomFromCovariance(covariance);
  EXPECT_FALSE(freedom.rotation);
  EXPECT_EQ(freedom.TangentSize(), 3);
  ceres::CostFunction* cost = PosePriorResidual::Create(measured, WhiteningOf(covariance));
  ASSERT_EQ(cost->num_residuals(), 3);
  Vector6d e;
  e << 0, 0, 0, 0.0004, -0.0002, 0.0001;
  const std::vector<double> b = Block(measured * ExpPose(e));
  const double* params[1] = {b.data()};
  double r[3];
  ASSERT_TRUE(cost->Evaluate(params, r, nullptr));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r[i], e[3 + i] / 1e-4, 1e-6);
  Check(cost, {b}, freedom);
}

TEST(Residuals, IntrinsicsPrior) {
  const CameraIntrinsics nominal = TestCamera();
  CameraIntrinsics moved = nominal;
  moved.fx_px += 2, moved.cy_px -= 3, moved.distortion[1] += 0.01;
  const std::vector<double> sigma_distortion = {0.05, 0.05, 0.001, 0.001, 0.02};
  Camera camera;
  camera.intrinsics = nominal;
  camera.intrinsics_sigma = Camera::IntrinsicsSigma{4.0, 6.0, sigma_distortion};
  ceres::CostFunction* cost = IntrinsicsPriorResidual::Create(nominal, *IntrinsicsCovariance(camera));
  ASSERT_EQ(cost->num_residuals(), 9);
  const std::vector<double> b = IntrinsicsValues(moved);
  const double* params[1] = {b.data()};
  double r[9];
  ASSERT_TRUE(cost->Evaluate(params, r, nullptr));
  // Whitened by independent sigmas: the squared norm is the sum of (difference / sigma)^2.
  double chi2 = 0;
  for (double v : r) chi2 += v * v;
  EXPECT_NEAR(chi2, 0.5 * 0.5 + 0.5 * 0.5 + 0.2 * 0.2, 1e-12);
  Check(cost, {b});
}

TEST(Residuals, IntrinsicsPriorWithACorrelatedCovariance) {
  // fx and fy correlated (rho 0.9): moving both together costs less than moving one alone, by the
  // Mahalanobis distance d^T C^-1 d.
  const CameraIntrinsics nominal = TestCamera();
  const int n = 4 + static_cast<int>(nominal.distortion.size());
  Eigen::MatrixXd c = Eigen::MatrixXd::Identity(n, n) * 1e-4;
  c.topLeftCorner<2, 2>() << 4.0, 3.6, 3.6, 4.0;
  c(2, 2) = c(3, 3) = 9.0;
  ceres::CostFunction* cost = IntrinsicsPriorResidual::Create(nominal, c);
  ASSERT_EQ(cost->num_residuals(), n);
  for (const Eigen::Vector2d& d : {Eigen::Vector2d(2, 2), Eigen::Vector2d(2, 0), Eigen::Vector2d(2, -2)}) {
    CameraIntrinsics moved = nominal;
    moved.fx_px += d.x(), moved.fy_px += d.y();
    const std::vector<double> b = IntrinsicsValues(moved);
    const double* params[1] = {b.data()};
    std::vector<double> r(n);
    ASSERT_TRUE(cost->Evaluate(params, r.data(), nullptr));
    double chi2 = 0;
    for (double v : r) chi2 += v * v;
    EXPECT_NEAR(chi2, d.dot(c.topLeftCorner<2, 2>().inverse() * d), 1e-9) << d.transpose();
  }
  Check(cost, {IntrinsicsValues(nominal)});
}

TEST(Manifolds, PoseManifoldsHoldTheirInvariants) {
  using namespace ceres;  // the invariants macro names Ceres' matchers unqualified
  std::mt19937 rng(8);
  for (const PoseFreedom& f : {PoseFreedom(), FreedomFromCovariance(DiagonalPoseCovariance(0.0, 1e-3)),
                               FreedomFromCovariance(DiagonalPoseCovariance(1e-3, 0.0))}) {
    std::unique_ptr<ceres::Manifold> owned(NewPoseManifold(f));
    const ceres::Manifold& m = *owned;
    EXPECT_EQ(m.TangentSize(), f.TangentSize());
    const std::vector<double> x = Block(RandomPose(&rng, 1.0));
    const Eigen::Map<const Eigen::VectorXd> xv(x.data(), 7);
    Eigen::VectorXd delta = Eigen::VectorXd::Random(m.TangentSize()) * 0.1;
    Eigen::VectorXd y(7);
    ASSERT_TRUE(m.Plus(x.data(), delta.data(), y.data()));
    EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(m, xv, delta, y, 1e-9);
  }
}

TEST(Manifolds, IntrinsicsManifoldHoldsItsInvariantsAndTiesTheAspectRatio) {
  using namespace ceres;  // the invariants macro names Ceres' matchers unqualified
  const double ratio = 595.5 / 596.4;
  const IntrinsicsManifold m({2, 3, 9, 10, 11, 12, 13, 14, 15, 16, 17}, true, ratio);
  EXPECT_EQ(m.TangentSize(), 18 - 11 - 1);  // fx follows fy
  const std::vector<double> x = IntrinsicsValues(TestCamera());
  const Eigen::Map<const Eigen::VectorXd> xv(x.data(), 18);
  Eigen::VectorXd delta = Eigen::VectorXd::Random(m.TangentSize());
  Eigen::VectorXd y(18);
  ASSERT_TRUE(m.Plus(x.data(), delta.data(), y.data()));
  EXPECT_NEAR(y[0] - x[0], ratio * (y[1] - x[1]), 1e-12);
  EXPECT_EQ(y[2], x[2]);
  EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(m, xv, delta, y, 1e-9);
}

}  // namespace
}  // namespace cellcal
