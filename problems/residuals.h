// The residuals of the joint bundle adjustment, as small functors with a templated operator() (MODEL.md):
//  - ReprojectionResidual: the points of one target seen in one image, whatever the camera and the target are
//    mounted on. The camera side is world_from_camera (a global camera) or world_from_flange *
//    flange_from_camera (the arm camera); the target side is world_from_target, or world_from_mount *
//    mount_from_target for a target on the flange, an object or a free board. Whitened by the pixel noise.
//  - PosePriorResidual: log(measured^-1 * estimated) of a pose block, whitened per axis; used for the robot's
//    reported flange poses and for marker offsets from CAD.
// Every pose parameter block is 7 doubles (pose_block.h): quaternion (w, x, y, z), translation (m).
#pragma once

#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>

#include <vector>

#include "problems/camera_model.h"
#include "problems/pose_block.h"

namespace cellcal {

// The intrinsics parameter block when intrinsics are refined: [fx, fy, cx, cy] (px) then the 14 distortion
// coefficients of cv::projectPoints; those beyond the camera's model are held at 0 by the manifold.
constexpr int kIntrinsicsBlockSize = 18;

// kCameraBlocks: 1 (world_from_camera) or 2 (world_from_flange, flange_from_camera).
// kTargetBlocks: 1 (world_from_target) or 2 (world_from_mount, mount_from_target).
// kIntrinsics: the intrinsics are a parameter block (last), else constants.
// Parameter blocks, in order: the camera side, the target side, [intrinsics].
template <int kCameraBlocks, int kTargetBlocks, bool kIntrinsics = false>
class ReprojectionResidual {
 public:
  static constexpr int kNumBlocks = kCameraBlocks + kTargetBlocks + (kIntrinsics ? 1 : 0);

  ReprojectionResidual(const CameraIntrinsics& intrinsics,
                       double pixel_sigma,
                       std::vector<Eigen::Vector3d> points_in_target,
                       std::vector<Eigen::Vector2d> observed_px)
      : focal_center_(intrinsics.FocalAndCenter()),
        distortion_(intrinsics.distortion),
        inv_sigma_(1.0 / pixel_sigma),
        points_(std::move(points_in_target)),
        observed_(std::move(observed_px)) {}

  int num_residuals() const { return 2 * static_cast<int>(points_.size()); }

  template <typename T>
  bool Evaluate(const T* const* blocks, T* residuals) const {
    T world_from_camera[7], world_from_target[7], camera_from_world[7], camera_from_target[7];
    if (kCameraBlocks == 1) {
      for (int i = 0; i < 7; ++i) world_from_camera[i] = blocks[0][i];
    } else {
      ComposePoses(blocks[0], blocks[1], world_from_camera);
    }
    if (kTargetBlocks == 1) {
      for (int i = 0; i < 7; ++i) world_from_target[i] = blocks[kCameraBlocks][i];
    } else {
      ComposePoses(blocks[kCameraBlocks], blocks[kCameraBlocks + 1], world_from_target);
    }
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
        // Behind the camera: a large, smooth penalty keeps the solver away without failing the evaluation.
        residuals[2 * k] = T(1e3) * (T(1) - pc[2]);
        residuals[2 * k + 1] = T(0);
        continue;
      }
      residuals[2 * k] = (uv[0] - T(observed_[k].x())) * T(inv_sigma_);
      residuals[2 * k + 1] = (uv[1] - T(observed_[k].y())) * T(inv_sigma_);
    }
    return true;
  }

  template <typename T>
  bool operator()(const T* a, const T* b, T* r) const {
    const T* blocks[2] = {a, b};
    return Evaluate(blocks, r);
  }
  template <typename T>
  bool operator()(const T* a, const T* b, const T* c, T* r) const {
    const T* blocks[3] = {a, b, c};
    return Evaluate(blocks, r);
  }
  template <typename T>
  bool operator()(const T* a, const T* b, const T* c, const T* d, T* r) const {
    const T* blocks[4] = {a, b, c, d};
    return Evaluate(blocks, r);
  }
  template <typename T>
  bool operator()(const T* a, const T* b, const T* c, const T* d, const T* e, T* r) const {
    const T* blocks[5] = {a, b, c, d, e};
    return Evaluate(blocks, r);
  }

  static ceres::CostFunction* Create(const CameraIntrinsics& intrinsics,
                                     double pixel_sigma,
                                     std::vector<Eigen::Vector3d> points,
                                     std::vector<Eigen::Vector2d> observed) {
    auto* f = new ReprojectionResidual(intrinsics, pixel_sigma, std::move(points), std::move(observed));
    const int n = f->num_residuals();
    constexpr int kI = kIntrinsicsBlockSize;
    if constexpr (!kIntrinsics && kNumBlocks == 2) {
      return new ceres::AutoDiffCostFunction<ReprojectionResidual, ceres::DYNAMIC, 7, 7>(f, n);
    } else if constexpr (!kIntrinsics && kNumBlocks == 3) {
      return new ceres::AutoDiffCostFunction<ReprojectionResidual, ceres::DYNAMIC, 7, 7, 7>(f, n);
    } else if constexpr (!kIntrinsics) {
      return new ceres::AutoDiffCostFunction<ReprojectionResidual, ceres::DYNAMIC, 7, 7, 7, 7>(f, n);
    } else if constexpr (kNumBlocks == 3) {
      return new ceres::AutoDiffCostFunction<ReprojectionResidual, ceres::DYNAMIC, 7, 7, kI>(f, n);
    } else if constexpr (kNumBlocks == 4) {
      return new ceres::AutoDiffCostFunction<ReprojectionResidual, ceres::DYNAMIC, 7, 7, 7, kI>(f, n);
    } else {
      return new ceres::AutoDiffCostFunction<ReprojectionResidual, ceres::DYNAMIC, 7, 7, 7, 7, kI>(f, n);
    }
  }

 private:
  Eigen::Vector4d focal_center_;
  std::vector<double> distortion_;
  double inv_sigma_;
  std::vector<Eigen::Vector3d> points_;
  std::vector<Eigen::Vector2d> observed_;
};

// r = [rotation vector of (measured^-1 * pose) / sigma_rotation_rad; its translation / sigma_translation_m].
// The error is expressed in the frame of the pose's child, as the simulator applies robot and marker noise.
class PosePriorResidual {
 public:
  PosePriorResidual(const Pose& measured, double sigma_translation_m, double sigma_rotation_rad)
      : measured_inverse_(ToBlock(measured.Inverse())),
        inv_sigma_t_(1.0 / sigma_translation_m),
        inv_sigma_r_(1.0 / sigma_rotation_rad) {}

  template <typename T>
  bool operator()(const T* pose, T* r) const {
    T m[7];
    for (int i = 0; i < 7; ++i) m[i] = T(measured_inverse_[i]);
    T delta[7];
    ComposePoses(m, pose, delta);
    T aa[3];
    ceres::QuaternionToAngleAxis(delta, aa);
    for (int i = 0; i < 3; ++i) {
      r[i] = aa[i] * T(inv_sigma_r_);
      r[3 + i] = delta[4 + i] * T(inv_sigma_t_);
    }
    return true;
  }

  static ceres::CostFunction* Create(const Pose& measured,
                                     double sigma_translation_m,
                                     double sigma_rotation_rad) {
    return new ceres::AutoDiffCostFunction<PosePriorResidual, 6, 7>(
        new PosePriorResidual(measured, sigma_translation_m, sigma_rotation_rad));
  }

 private:
  PoseBlock measured_inverse_;
  double inv_sigma_t_, inv_sigma_r_;
};

// Prior on an intrinsics block: (value - nominal) / sigma for fx, fy, cx, cy and each distortion coefficient
// of the camera's model (the held-at-zero ones carry no residual).
class IntrinsicsPriorResidual {
 public:
  IntrinsicsPriorResidual(const CameraIntrinsics& nominal,
                          double sigma_focal_px,
                          double sigma_center_px,
                          std::vector<double> sigma_distortion)
      : nominal_(nominal.FocalAndCenter()),
        distortion_(nominal.distortion),
        sigma_distortion_(std::move(sigma_distortion)),
        sigma_focal_(sigma_focal_px),
        sigma_center_(sigma_center_px) {}

  template <typename T>
  bool operator()(const T* in, T* r) const {
    r[0] = (in[0] - T(nominal_[0])) / T(sigma_focal_);
    r[1] = (in[1] - T(nominal_[1])) / T(sigma_focal_);
    r[2] = (in[2] - T(nominal_[2])) / T(sigma_center_);
    r[3] = (in[3] - T(nominal_[3])) / T(sigma_center_);
    for (size_t i = 0; i < distortion_.size(); ++i)
      r[4 + i] = (in[4 + i] - T(distortion_[i])) / T(sigma_distortion_[i]);
    return true;
  }

  static ceres::CostFunction* Create(const CameraIntrinsics& nominal,
                                     double sigma_focal_px,
                                     double sigma_center_px,
                                     std::vector<double> sigma_distortion) {
    auto* f =
        new IntrinsicsPriorResidual(nominal, sigma_focal_px, sigma_center_px, std::move(sigma_distortion));
    return new ceres::AutoDiffCostFunction<IntrinsicsPriorResidual, ceres::DYNAMIC, kIntrinsicsBlockSize>(
        f, 4 + static_cast<int>(nominal.distortion.size()));
  }

 private:
  Eigen::Vector4d nominal_;
  std::vector<double> distortion_, sigma_distortion_;
  double sigma_focal_, sigma_center_;
};

// Holds fx = ratio * fy on an intrinsics block (OpenCV's CALIB_FIX_ASPECT_RATIO): a stiff residual of 1e-3
// px, stiff enough to hold the ratio and soft enough to leave the common focal length observable to the
// eigenvalue test.
class AspectRatioResidual {
 public:
  explicit AspectRatioResidual(double ratio) : ratio_(ratio) {}
  template <typename T>
  bool operator()(const T* in, T* r) const {
    r[0] = (in[0] - T(ratio_) * in[1]) * T(1e3);
    return true;
  }
  static ceres::CostFunction* Create(double ratio) {
    return new ceres::AutoDiffCostFunction<AspectRatioResidual, 1, kIntrinsicsBlockSize>(
        new AspectRatioResidual(ratio));
  }

 private:
  double ratio_;
};

}  // namespace cellcal
