// The reprojection residual of one target view with analytic derivatives, the form the solver uses (the
// templated ReprojectionResidual of residuals.h, differentiated automatically, is its reference and is
// checked against it in residuals_test). The pose chain (camera side and target side, one or two blocks
// each) is composed once per view with its 7x7 Jacobians; each point then costs one rotation, one
// projection and a 2x7 product per block. A robust loss, when given, acts on each point alone inside the
// block (residual sqrt(rho(s)) along the point's error, s its squared whitened error): the cost is exactly
// the sum of rho over the points that per-point blocks with a Ceres loss would have, so the minimum is the
// same, and one block per view keeps the problem small.
#pragma once

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "problems/camera_model.h"
#include "problems/pose_jacobians.h"

namespace cellcal {

// A target's motion at a snapshot, in its own frame: where it is dt later is Exp(dt twist + dt^2 / 2 rate),
// Exp(v) the rotation by v[0..2] and the translation v[3..5] (rad, m; per second, or per snapshot step).
struct TargetMotion {
  Eigen::Matrix<double, 6, 1> twist = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 1> rate = Eigen::Matrix<double, 6, 1>::Zero();
};

class ReprojectionCost final : public ceres::CostFunction {
 public:
  // Parameter blocks in the order of ReprojectionResidual: the camera side (`camera_blocks` pose blocks,
  // world_from_camera or world_from_mount, mount_from_camera), the target side (`target_blocks`), then the
  // 18-value intrinsics block when `refine_intrinsics`. `sigmas_px`: the 1-sigma of each point (px).
  // `loss`: per-point robust loss on the whitened squared error (none when null). `effect_centre`: one more
  // pose block after the target side, a perturbation of the target's pose as this view sees it, about this
  // point (target frame; the centroid of the view's points) and in the target's axes (the view's own error,
  // SolveOptions::view_effect).
  // `clock_motion`: the target's motion; one more 2-value block before the view's effect, the camera's clock
  // offset dt (s) and its line time (s per image row): the camera saw the target where its motion took it dt
  // later (the whole view), or with `rolling_shutter` dt + line time * (row - height / 2) later (each point
  // at its observed row: dt is the middle row's; without it the line time has no effect). The view's effect
  // is composed first, then the motion.
  ReprojectionCost(int camera_blocks,
                   int target_blocks,
                   bool refine_intrinsics,
                   const CameraIntrinsics& intrinsics,
                   const std::vector<double>& sigmas_px,
                   std::vector<Eigen::Vector3d> points_in_target,
                   std::vector<Eigen::Vector2d> observed_px,
                   std::shared_ptr<const ceres::LossFunction> loss = nullptr,
                   const Eigen::Vector3d* effect_centre = nullptr,
                   const TargetMotion* clock_motion = nullptr,
                   bool rolling_shutter = false);

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  void MoveAlongMotion(double t, double row, double* pose, PoseJacobian* chain) const;
  void ApplyViewEffect(const double* const* parameters,
                       double* camera_from_target,
                       PoseJacobian* chain) const;
  // Point p behind the camera: its residuals and Jacobian rows 0.
  void ZeroPoint(int p, double* residuals_of_p, double** jacobians) const;
  // Point p's Jacobian rows in every requested block: the loss model times the whitened derivatives.
  template <int kRows>
  void WriteJacobians(int p,
                      const Eigen::Matrix<double, kRows, 2>& model,
                      const Eigen::Matrix<double, 2, 7>& d_pose,
                      const PoseJacobian* chain,
                      const Eigen::Matrix<double, 2, kIntrinsicsBlockSize>* d_intrinsics,
                      double** jacobians) const;

  int camera_blocks_, target_blocks_;
  int clock_block_, effect_block_;  // their parameter index, or -1
  int pose_blocks_;                 // camera side, target side, the clock and the view's effect
  bool rolling_shutter_;
  double middle_row_ = 0;  // px: the row whose time is the view's dt
  TargetMotion clock_motion_;
  bool refine_intrinsics_;
  double focal_center_[4];
  double distortion_[14] = {};
  int num_distortion_;
  std::vector<double> inv_sigma_;
  std::vector<Eigen::Vector3d> points_;
  Eigen::Vector3d centroid_ = Eigen::Vector3d::Zero();  // where a view effect turns the target
  std::vector<Eigen::Vector2d> observed_;
  std::shared_ptr<const ceres::LossFunction> loss_;
};

}  // namespace cellcal
