// The residuals of the joint bundle adjustment, as small functors with a templated operator() (MODEL.md),
// each made into a Ceres cost function by one variadic Create (the AutoDiffCostFunctor base):
//  - ReprojectionResidual: the points of one target seen in one image, whatever the camera and the target are
//    mounted on. The camera side is world_from_camera (a global camera) or world_from_flange *
//    flange_from_camera (the arm camera); the target side is world_from_target, or world_from_mount *
//    mount_from_target for a target on the flange, an object or a free board. Whitened by the pixel noise.
//  - PosePriorResidual: the error of a pose block against a measurement, whitened by its covariance; used for
//  the
//    robot's reported flange poses and for marker offsets from CAD.
//  - IntrinsicsPriorResidual: an intrinsics block against its nominal value, per parameter.
// Every pose parameter block is 7 doubles (pose_block.h): quaternion (w, x, y, z), translation (m).
#pragma once

#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>

#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "problems/camera_model.h"
#include "problems/cell.h"
#include "problems/pose_block.h"

namespace cellcal {

// The sizes of a cost function's parameter blocks, as a type.
template <int... kSizes>
struct BlockSizes {};

namespace internal {
template <typename A, typename B>
struct ConcatSizes;
template <int... kA, int... kB>
struct ConcatSizes<BlockSizes<kA...>, BlockSizes<kB...>> {
  using type = BlockSizes<kA..., kB...>;
};
template <int kCount, int kSize>
struct RepeatSize {
  using type = typename ConcatSizes<BlockSizes<kSize>, typename RepeatSize<kCount - 1, kSize>::type>::type;
};
template <int kSize>
struct RepeatSize<0, kSize> {
  using type = BlockSizes<>;
};
}  // namespace internal

// The one Create of every residual functor: new Functor(args...) wrapped in Ceres' autodiff cost function.
// With kNumResiduals = ceres::DYNAMIC the functor says how many residuals it has (num_residuals()).
template <typename Functor, int kNumResiduals, typename Sizes>
class AutoDiffCostFunctor;
template <typename Functor, int kNumResiduals, int... kSizes>
class AutoDiffCostFunctor<Functor, kNumResiduals, BlockSizes<kSizes...>> {
 public:
  static constexpr int kNumBlocks = sizeof...(kSizes);
  template <typename... Args>
  static ceres::CostFunction* Create(Args&&... args) {
    auto* functor = new Functor(std::forward<Args>(args)...);
    if constexpr (kNumResiduals == ceres::DYNAMIC) {
      return new ceres::AutoDiffCostFunction<Functor, kNumResiduals, kSizes...>(functor,
                                                                                functor->num_residuals());
    } else {
      return new ceres::AutoDiffCostFunction<Functor, kNumResiduals, kSizes...>(functor);
    }
  }
};

// Parameter blocks, in order: the camera side (1: world_from_camera, or 2: world_from_flange,
// flange_from_camera), the target side (1: world_from_target, or 2: world_from_mount, mount_from_target),
// then the intrinsics when they are refined (else constants).
template <int kCameraBlocks, int kTargetBlocks, bool kIntrinsics>
using ReprojectionBlockSizes = typename internal::ConcatSizes<
    typename internal::RepeatSize<kCameraBlocks + kTargetBlocks, kPoseBlockSize>::type,
    typename internal::RepeatSize<kIntrinsics ? 1 : 0, kIntrinsicsBlockSize>::type>::type;

template <int kCameraBlocks, int kTargetBlocks, bool kIntrinsics>
class ReprojectionResidual
    : public AutoDiffCostFunctor<ReprojectionResidual<kCameraBlocks, kTargetBlocks, kIntrinsics>,
                                 ceres::DYNAMIC,
                                 ReprojectionBlockSizes<kCameraBlocks, kTargetBlocks, kIntrinsics>> {
 public:
  static constexpr int kBlocks = kCameraBlocks + kTargetBlocks + (kIntrinsics ? 1 : 0);

  // `pixel_sigmas`: 1-sigma per image axis of each point (px).
  ReprojectionResidual(const CameraIntrinsics& intrinsics,
                       const std::vector<double>& pixel_sigmas,
                       std::vector<Eigen::Vector3d> points_in_target,
                       std::vector<Eigen::Vector2d> observed_px)
      : focal_center_(intrinsics.FocalAndCenter()),
        distortion_(intrinsics.distortion),
        points_(std::move(points_in_target)),
        observed_(std::move(observed_px)) {
    for (double s : pixel_sigmas) inv_sigma_.push_back(1.0 / s);
  }

  int num_residuals() const { return 2 * static_cast<int>(points_.size()); }

  // (block_0, ..., block_{kBlocks-1}, residuals), as Ceres calls it.
  template <typename... Pointers>
  bool operator()(Pointers... pointers) const {
    static_assert(sizeof...(Pointers) == kBlocks + 1, "one pointer per parameter block, then the residuals");
    using T =
        std::remove_const_t<std::remove_pointer_t<std::tuple_element_t<kBlocks, std::tuple<Pointers...>>>>;
    const T* const blocks[] = {pointers...};
    return Evaluate(blocks, std::get<kBlocks>(std::forward_as_tuple(pointers...)));
  }

 private:
  template <typename T>
  bool Evaluate(const T* const* blocks, T* residuals) const {
    T world_from_camera[7], world_from_target[7], camera_from_world[7], camera_from_target[7];
    ComposeChain<T, kCameraBlocks>(blocks, world_from_camera);
    ComposeChain<T, kTargetBlocks>(blocks + kCameraBlocks, world_from_target);
    InvertPose(world_from_camera, camera_from_world);
    ComposePoses(camera_from_world, world_from_target, camera_from_target);
    T fc[4];
    T dist[14];
    const int nd = static_cast<int>(distortion_.size());
    if constexpr (kIntrinsics) {
      const T* in = blocks[kCameraBlocks + kTargetBlocks];
      for (int i = 0; i < 4; ++i) fc[i] = in[i];
      for (int i = 0; i < nd; ++i) dist[i] = in[4 + i];
    } else {
      for (int i = 0; i < 4; ++i) fc[i] = T(focal_center_[i]);
      for (int i = 0; i < nd; ++i) dist[i] = T(distortion_[i]);
    }
    for (size_t k = 0; k < points_.size(); ++k) {
      const T p[3] = {T(points_[k].x()), T(points_[k].y()), T(points_[k].z())};
      T pc[3], uv[2];
      TransformPoint(camera_from_target, p, pc);
      if (!ProjectPoint(fc, dist, nd, pc, uv)) {
        // Behind the camera: no information about this point here (as COLMAP does), never a jump in the cost.
        residuals[2 * k] = T(0);
        residuals[2 * k + 1] = T(0);
        continue;
      }
      residuals[2 * k] = (uv[0] - T(observed_[k].x())) * T(inv_sigma_[k]);
      residuals[2 * k + 1] = (uv[1] - T(observed_[k].y())) * T(inv_sigma_[k]);
    }
    return true;
  }

  // out = world_from_x: the single block, or mount * frame.
  template <typename T, int kChainBlocks>
  static void ComposeChain(const T* const* chain, T* out) {
    if constexpr (kChainBlocks == 1) {
      for (int i = 0; i < kPoseBlockSize; ++i) out[i] = chain[0][i];
    } else {
      ComposePoses(chain[0], chain[1], out);
    }
  }

  Eigen::Vector4d focal_center_;
  std::vector<double> distortion_;
  std::vector<double> inv_sigma_;
  std::vector<Eigen::Vector3d> points_;
  std::vector<Eigen::Vector2d> observed_;
};

// The reprojection cost of one target view, for the block counts the view's chains need (1 or 2 each), with
// the 1-sigma (px) of each point.
ceres::CostFunction* CreateReprojectionCost(int camera_blocks,
                                            int target_blocks,
                                            bool refine_intrinsics,
                                            const CameraIntrinsics& intrinsics,
                                            const std::vector<double>& pixel_sigmas,
                                            std::vector<Eigen::Vector3d> points_in_target,
                                            std::vector<Eigen::Vector2d> observed_px);

// Rows of the whitening of a pose covariance over [rotation (rad), translation (m)]: one row per component
// with a positive variance, W^T W = the inverse covariance of those components. Components of variance 0 are
// exact: the manifold holds them (PoseManifold), no row whitens them.
using PoseWhitening = Eigen::Matrix<double, Eigen::Dynamic, 6>;
PoseWhitening WhiteningOf(const Matrix6d& covariance);

// r = W [rotation vector; translation] of the pose block `error` (measured^-1 * pose), one row per row of W.
template <typename T>
void WhitenPoseError(const PoseWhitening& whitening, const T* error, T* r) {
  T e[6];
  ceres::QuaternionToAngleAxis(error, e);
  for (int i = 0; i < 3; ++i) e[3 + i] = error[4 + i];
  for (int row = 0; row < whitening.rows(); ++row) {
    r[row] = T(0);
    for (int col = 0; col < 6; ++col)
      if (whitening(row, col) != 0.0) r[row] += T(whitening(row, col)) * e[col];
  }
}

// r = W [rotation vector of (measured^-1 * pose); its translation]: the error in the frame of the pose's
// child, as the simulator applies robot and marker noise.
class PosePriorResidual
    : public AutoDiffCostFunctor<PosePriorResidual, ceres::DYNAMIC, BlockSizes<kPoseBlockSize>> {
 public:
  PosePriorResidual(const Pose& measured, PoseWhitening whitening)
      : measured_inverse_(ToBlock(measured.Inverse())), whitening_(std::move(whitening)) {}

  int num_residuals() const { return static_cast<int>(whitening_.rows()); }

  template <typename T>
  bool operator()(const T* pose, T* r) const {
    T m[7];
    for (int i = 0; i < 7; ++i) m[i] = T(measured_inverse_[i]);
    T delta[7];
    ComposePoses(m, pose, delta);
    WhitenPoseError(whitening_, delta, r);
    return true;
  }

 private:
  PoseBlock measured_inverse_;
  PoseWhitening whitening_;
};

// Prior on an intrinsics block: the difference from the nominal values over [fx, fy, cx, cy, the camera
// model's distortion coefficients], whitened by their covariance (a full matrix, e.g. from an intrinsic
// calibration; a direction of zero variance carries no residual). The held-at-zero coefficients beyond the
// model carry none either.
class IntrinsicsPriorResidual
    : public AutoDiffCostFunctor<IntrinsicsPriorResidual, ceres::DYNAMIC, BlockSizes<kIntrinsicsBlockSize>> {
 public:
  IntrinsicsPriorResidual(const CameraIntrinsics& nominal, const Eigen::MatrixXd& covariance);

  int num_residuals() const { return static_cast<int>(whitening_.rows()); }

  template <typename T>
  bool operator()(const T* in, T* r) const {
    const int n = static_cast<int>(nominal_.size());
    for (int k = 0; k < whitening_.rows(); ++k) {
      r[k] = T(0);
      for (int i = 0; i < n; ++i) r[k] += T(whitening_(k, i)) * (in[i] - T(nominal_[i]));
    }
    return true;
  }

 private:
  Eigen::VectorXd nominal_;    // fx, fy, cx, cy, distortion
  Eigen::MatrixXd whitening_;  // rank x n: D^-1/2 V^T of the covariance's eigen decomposition
};

}  // namespace cellcal
