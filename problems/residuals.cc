// The residuals' non-template parts (see residuals.h): the choice of reprojection variant for a view's
// chains, and the whitening of a pose covariance and of an intrinsics covariance.
#include "problems/residuals.h"

#include <glog/logging.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace cellcal {
namespace {

template <int kCameraBlocks, int kTargetBlocks, bool kIntrinsics>
ceres::CostFunction* CreateVariant(const CameraIntrinsics& intrinsics,
                                   const std::vector<double>& pixel_sigmas,
                                   std::vector<Eigen::Vector3d> points,
                                   std::vector<Eigen::Vector2d> observed) {
  return ReprojectionResidual<kCameraBlocks, kTargetBlocks, kIntrinsics>::Create(
      intrinsics, pixel_sigmas, std::move(points), std::move(observed));
}

using VariantFactory = ceres::CostFunction* (*)(const CameraIntrinsics&,
                                                const std::vector<double>&,
                                                std::vector<Eigen::Vector3d>,
                                                std::vector<Eigen::Vector2d>);

// [camera blocks - 1][target blocks - 1][refine intrinsics]
constexpr VariantFactory kVariants[2][2][2] = {
    {{CreateVariant<1, 1, false>, CreateVariant<1, 1, true>},
     {CreateVariant<1, 2, false>, CreateVariant<1, 2, true>}},
    {{CreateVariant<2, 1, false>, CreateVariant<2, 1, true>},
     {CreateVariant<2, 2, false>, CreateVariant<2, 2, true>}},
};

}  // namespace

ceres::CostFunction* CreateReprojectionCost(int camera_blocks,
                                            int target_blocks,
                                            bool refine_intrinsics,
                                            const CameraIntrinsics& intrinsics,
                                            const std::vector<double>& pixel_sigmas,
                                            std::vector<Eigen::Vector3d> points_in_target,
                                            std::vector<Eigen::Vector2d> observed_px) {
  CHECK(camera_blocks == 1 || camera_blocks == 2) << camera_blocks;
  CHECK(target_blocks == 1 || target_blocks == 2) << target_blocks;
  CHECK_EQ(points_in_target.size(), observed_px.size());
  CHECK_EQ(points_in_target.size(), pixel_sigmas.size());
  return kVariants[camera_blocks - 1][target_blocks - 1][refine_intrinsics ? 1 : 0](
      intrinsics, pixel_sigmas, std::move(points_in_target), std::move(observed_px));
}

PoseWhitening WhiteningOf(const Matrix6d& covariance) {
  std::vector<int> free;
  for (int i = 0; i < 6; ++i)
    if (covariance(i, i) > 0) free.push_back(i);
  const int k = static_cast<int>(free.size());
  PoseWhitening w = PoseWhitening::Zero(k, 6);
  const Matrix6d off_diagonal = covariance - Matrix6d(covariance.diagonal().asDiagonal());
  if (off_diagonal.isZero(0)) {
    for (int r = 0; r < k; ++r) w(r, free[r]) = 1.0 / std::sqrt(covariance(free[r], free[r]));
    return w;
  }
  Eigen::MatrixXd sub(k, k);
  for (int r = 0; r < k; ++r)
    for (int c = 0; c < k; ++c) sub(r, c) = covariance(free[r], free[c]);
  const Eigen::LLT<Eigen::MatrixXd> llt(sub);
  CHECK(llt.info() == Eigen::Success) << "pose covariance not positive definite on its free components";
  // W_free = L^-1, so that W_free^T W_free = sub^-1.
  const Eigen::MatrixXd l_inverse = llt.matrixL().solve(Eigen::MatrixXd::Identity(k, k));
  for (int r = 0; r < k; ++r)
    for (int c = 0; c < k; ++c) w(r, free[c]) = l_inverse(r, c);
  return w;
}

IntrinsicsPriorResidual::IntrinsicsPriorResidual(const CameraIntrinsics& nominal,
                                                 const Eigen::MatrixXd& covariance) {
  const int n = 4 + static_cast<int>(nominal.distortion.size());
  CHECK_EQ(covariance.rows(), n) << "intrinsics covariance over fx, fy, cx, cy and the distortion";
  nominal_.resize(n);
  nominal_.head<4>() = nominal.FocalAndCenter();
  for (int i = 4; i < n; ++i) nominal_[i] = nominal.distortion[i - 4];
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (covariance + covariance.transpose()));
  const double largest = std::max(es.eigenvalues().maxCoeff(), 0.0);
  std::vector<int> kept;
  for (int k = 0; k < n; ++k)
    if (es.eigenvalues()[k] > 1e-14 * largest && es.eigenvalues()[k] > 0) kept.push_back(k);
  whitening_.resize(static_cast<int>(kept.size()), n);
  for (size_t k = 0; k < kept.size(); ++k)
    whitening_.row(static_cast<int>(k)) =
        es.eigenvectors().col(kept[k]).transpose() / std::sqrt(es.eigenvalues()[kept[k]]);
}

}  // namespace cellcal
