// Implementation of the analytic reprojection cost (see reprojection_cost.h). It composes the model's
// derivatives: the pose chain's from pose_jacobians.h, the projection's from camera_model.h
// (ProjectPointWithJacobians), so that it differentiates exactly what the templated reference evaluates, in
// the 7-value ambient pose blocks as automatic differentiation takes it.
#include "problems/reprojection_cost.h"

#include <glog/logging.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "problems/pose_jacobians.h"

namespace cellcal {
namespace {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

// world_from_x of one side: its single block, or mount * frame with the Jacobians in both (d_blocks[0..1]).
void ComposeSide(const double* const* blocks, int count, double* out, PoseJacobian* d_blocks) {
  if (count == 1) {
    std::copy(blocks[0], blocks[0] + 7, out);
  } else {
    ComposePosesWithJacobians(blocks[0], blocks[1], out, &d_blocks[0], &d_blocks[1]);
  }
}

// d camera_from_target / d each block of one side, from d camera_from_target / d world_from_x (a single
// block's Jacobian is that one; no product with the identity).
void ChainSide(const PoseJacobian& d_side, int count, const PoseJacobian* d_blocks, PoseJacobian* chain) {
  if (count == 1) {
    chain[0] = d_side;
  } else {
    chain[0] = d_side * d_blocks[0];
    chain[1] = d_side * d_blocks[1];
  }
}

// camera_from_target = (world_from_camera)^-1 world_from_target, and its Jacobian in every pose block
// (chain[b], when chain is not null).
void ComposeChain(
    const double* const* parameters, int camera_blocks, int target_blocks, double* out, PoseJacobian* chain) {
  double world_from_camera[7], world_from_target[7], camera_from_world[7];
  PoseJacobian d_camera[2], d_target[2], d_inverse, d_left, d_right;
  ComposeSide(parameters, camera_blocks, world_from_camera, d_camera);
  ComposeSide(parameters + camera_blocks, target_blocks, world_from_target, d_target);
  InvertPoseWithJacobian(world_from_camera, camera_from_world, &d_inverse);
  ComposePosesWithJacobians(camera_from_world, world_from_target, out, &d_left, &d_right);
  if (!chain) return;
  ChainSide(d_left * d_inverse, camera_blocks, d_camera, chain);
  ChainSide(d_right, target_blocks, d_target, chain + camera_blocks);
}

// Per-point robust loss on the whitened error e: returns f with residual f e, f = sqrt(rho(s) / s) so that
// the cost is rho(s) / 2, and the rows of its Jacobian model in `model`: the model of Ceres' loss on a point
// (which takes rho'' as 0 for Huber and Cauchy). With n = e / |e|, rows A de, A = (rho' / f) n n^T +
// sqrt(rho') (1 - n n^T), and a third row c n^T de with residual 0 and c^2 = rho' - (rho' / f)^2: the
// gradient A^T f e = rho' e is exact and the curvature is rho' J^T J in every direction (two rows could not
// hold it along the error as well). Without a loss, f = 1 and the model is the identity.
double RobustModel(const ceres::LossFunction* loss, const Vec2& e, Eigen::Matrix<double, 3, 2>* model) {
  model->setZero();
  model->topRows<2>().setIdentity();
  if (!loss) return 1;
  const double s = e.squaredNorm();
  double rho[3];
  loss->Evaluate(s, rho);
  const double root = std::sqrt(rho[1]);
  if (!(s > 1e-300 && rho[0] > 0)) {
    model->topRows<2>() *= root;
    return root;  // rho(s) ~ rho'(0) s near 0
  }
  const double f = std::sqrt(rho[0] / s);
  const Vec2 n = e / std::sqrt(s);
  const double along = rho[1] / f;
  model->topRows<2>() = root * Eigen::Matrix2d::Identity() + (along - root) * n * n.transpose();
  model->row(2) = std::sqrt(std::max(0.0, rho[1] - along * along)) * n.transpose();
  return f;
}

// The pose block of Exp(r) (rotation by r[0..2], translation r[3..5]) and its derivative along dr.
void ExpBlock(const Eigen::Matrix<double, 6, 1>& r,
              const Eigen::Matrix<double, 6, 1>& dr,
              double* block,
              Eigen::Matrix<double, 7, 1>* d_block) {
  const Vec3 w = r.head<3>(), dw = dr.head<3>();
  const double theta = w.norm();
  double s = 0.5, ds = 0;  // sin(theta / 2) / theta and its derivative in theta (limits at 0)
  if (theta > 1e-8) {
    s = std::sin(0.5 * theta) / theta;
    ds = (0.5 * theta * std::cos(0.5 * theta) - std::sin(0.5 * theta)) / (theta * theta);
  }
  block[0] = std::cos(0.5 * theta);
  (*d_block)[0] = theta > 1e-8 ? -0.5 * std::sin(0.5 * theta) * w.dot(dw) / theta : 0.0;
  const Vec3 dv = s * dw + (theta > 1e-8 ? ds * w.dot(dw) / theta : 0.0) * w;
  for (int i = 0; i < 3; ++i) {
    block[1 + i] = s * w[i], (*d_block)[1 + i] = dv[i];
    block[4 + i] = r[3 + i], (*d_block)[4 + i] = dr[3 + i];
  }
}

}  // namespace

// camera_from_target <- camera_from_target * centre * effect * centre^-1: the effect (its block) moves the
// target about the view's centre, in the target's axes; the chain's Jacobians are
// carried through it (chain null: values only).
void ReprojectionCost::ApplyViewEffect(const double* const* parameters,
                                       double* camera_from_target,
                                       PoseJacobian* chain) const {
  const int effect = effect_block_, chain_blocks = camera_blocks_ + target_blocks_;
  const double centre[7] = {1, 0, 0, 0, centroid_.x(), centroid_.y(), centroid_.z()};
  const double uncentre[7] = {1, 0, 0, 0, -centroid_.x(), -centroid_.y(), -centroid_.z()};
  double centred[7], moved[7];
  PoseJacobian d_centred, d_moved_centred, d_moved_effect, d_out, unused;
  ComposePosesWithJacobians(camera_from_target, centre, centred, &d_centred, &unused);
  ComposePosesWithJacobians(centred, parameters[effect], moved, &d_moved_centred, &d_moved_effect);
  ComposePosesWithJacobians(moved, uncentre, camera_from_target, &d_out, &unused);
  if (!chain) return;
  const PoseJacobian d_chain = d_out * d_moved_centred * d_centred;
  for (int b = 0; b < chain_blocks; ++b) chain[b] = (d_chain * chain[b]).eval();
  chain[effect] = d_out * d_moved_effect;
}

// pose <- pose * Exp(t twist + t^2 / 2 rate): the target where it was t (s) later along its motion, with the
// chain's Jacobians carried through it (every block but the clock's) and the clock block's columns [d / d dt,
// d / d line time] = [1, row] d / d t in the clock block's entry (chain null: values only).
void ReprojectionCost::MoveAlongMotion(double t, double row, double* pose, PoseJacobian* chain) const {
  double moved[7], out[7];
  Eigen::Matrix<double, 7, 1> d_moved;
  ExpBlock(t * clock_motion_.twist + 0.5 * t * t * clock_motion_.rate,
           clock_motion_.twist + t * clock_motion_.rate, moved, &d_moved);
  PoseJacobian d_pose, d_clock;
  ComposePosesWithJacobians(pose, moved, out, &d_pose, &d_clock);
  std::copy(out, out + 7, pose);
  if (!chain) return;
  for (int b = 0; b < pose_blocks_; ++b)
    if (b != clock_block_) chain[b] = (d_pose * chain[b]).eval();
  chain[clock_block_].setZero();
  chain[clock_block_].col(0) = d_clock * d_moved;
  chain[clock_block_].col(1) = row * chain[clock_block_].col(0);
}

ReprojectionCost::ReprojectionCost(int camera_blocks,
                                   int target_blocks,
                                   bool refine_intrinsics,
                                   const CameraIntrinsics& intrinsics,
                                   const std::vector<double>& sigmas_px,
                                   std::vector<Eigen::Vector3d> points_in_target,
                                   std::vector<Eigen::Vector2d> observed_px,
                                   std::shared_ptr<const ceres::LossFunction> loss,
                                   const Eigen::Vector3d* effect_centre,
                                   const TargetMotion* clock_motion,
                                   bool rolling_shutter)
    : camera_blocks_(camera_blocks),
      target_blocks_(target_blocks),
      clock_block_(clock_motion ? camera_blocks + target_blocks : -1),
      effect_block_(effect_centre ? camera_blocks + target_blocks + (clock_motion ? 1 : 0) : -1),
      pose_blocks_(camera_blocks + target_blocks + (effect_centre ? 1 : 0) + (clock_motion ? 1 : 0)),
      rolling_shutter_(clock_motion && rolling_shutter),
      refine_intrinsics_(refine_intrinsics),
      num_distortion_(static_cast<int>(intrinsics.distortion.size())),
      points_(std::move(points_in_target)),
      observed_(std::move(observed_px)),
      loss_(std::move(loss)) {
  CHECK(camera_blocks == 1 || camera_blocks == 2) << camera_blocks;
  CHECK(target_blocks == 1 || target_blocks == 2) << target_blocks;
  CHECK_EQ(points_.size(), observed_.size());
  CHECK_EQ(points_.size(), sigmas_px.size());
  CHECK_LE(num_distortion_, 14);
  const Eigen::Vector4d fc = intrinsics.FocalAndCenter();
  for (int i = 0; i < 4; ++i) focal_center_[i] = fc[i];
  for (int i = 0; i < num_distortion_; ++i) distortion_[i] = intrinsics.distortion[i];
  if (clock_motion) clock_motion_ = *clock_motion;
  middle_row_ = 0.5 * intrinsics.height_px;
  if (effect_centre) centroid_ = *effect_centre;
  for (double s : sigmas_px) inv_sigma_.push_back(1.0 / s);
  set_num_residuals((loss_ ? 3 : 2) * static_cast<int>(points_.size()));
  for (int i = 0; i < pose_blocks_; ++i)
    mutable_parameter_block_sizes()->push_back(i == clock_block_ ? 2 : 7);
  if (refine_intrinsics) mutable_parameter_block_sizes()->push_back(kIntrinsicsBlockSize);
}

bool ReprojectionCost::Evaluate(double const* const* parameters,
                                double* residuals,
                                double** jacobians) const {
  const int num_pose_blocks = pose_blocks_;
  double camera_from_target[7];
  PoseJacobian chain[6];
  ComposeChain(parameters, camera_blocks_, target_blocks_, camera_from_target, jacobians ? chain : nullptr);
  if (effect_block_ >= 0) ApplyViewEffect(parameters, camera_from_target, jacobians ? chain : nullptr);
  const double dt = clock_block_ >= 0 ? parameters[clock_block_][0] : 0.0,
               line_time = clock_block_ >= 0 ? parameters[clock_block_][1] : 0.0;
  // The view's clock: one time for the whole view, or with a rolling shutter one per point (its row's).
  if (clock_block_ >= 0 && !rolling_shutter_)
    MoveAlongMotion(dt, 0.0, camera_from_target, jacobians ? chain : nullptr);
  const double* fc = refine_intrinsics_ ? parameters[num_pose_blocks] : focal_center_;
  const double* dist = refine_intrinsics_ ? parameters[num_pose_blocks] + 4 : distortion_;
  const bool want_intrinsics = jacobians && refine_intrinsics_ && jacobians[num_pose_blocks];
  Eigen::Matrix3d rotation = RotationMatrixOfBlock(camera_from_target);
  Vec3 translation(camera_from_target[4], camera_from_target[5], camera_from_target[6]);
  const int rows_per_point = loss_ ? 3 : 2;
  double point_pose[7];
  PoseJacobian point_chain[6];
  for (int p = 0; p < static_cast<int>(points_.size()); ++p) {
    double* r = residuals + rows_per_point * p;
    const double* pose = camera_from_target;
    const PoseJacobian* pose_chain = chain;
    if (rolling_shutter_) {
      std::copy(camera_from_target, camera_from_target + 7, point_pose);
      if (jacobians) std::copy(chain, chain + pose_blocks_, point_chain);
      const double row = observed_[p].y() - middle_row_;
      MoveAlongMotion(dt + line_time * row, row, point_pose, jacobians ? point_chain : nullptr);
      pose = point_pose, pose_chain = point_chain;
      rotation = RotationMatrixOfBlock(point_pose);
      translation = Vec3(point_pose[4], point_pose[5], point_pose[6]);
    }
    Vec2 uv;
    Eigen::Matrix<double, 2, 3> d_point;
    Eigen::Matrix<double, 2, kIntrinsicsBlockSize> d_intrinsics;
    if (!ProjectPointWithJacobians(fc, dist, num_distortion_, rotation * points_[p] + translation, &uv,
                                   jacobians ? &d_point : nullptr,
                                   want_intrinsics ? &d_intrinsics : nullptr)) {
      ZeroPoint(p, r, jacobians);  // behind the camera: no information here, as the reference has it
      continue;
    }
    const Vec2 e = (uv - observed_[p]) * inv_sigma_[p];
    Eigen::Matrix<double, 3, 2> model;
    const double f = RobustModel(loss_.get(), e, &model);
    r[0] = f * e.x(), r[1] = f * e.y();
    if (loss_) r[2] = 0;
    if (!jacobians) continue;
    // The whitened pixels' derivatives in camera_from_target's 7 values and in the intrinsics block.
    const Eigen::Matrix<double, 2, 7> d_pose =
        ThroughTransformPoint<2>(inv_sigma_[p] * d_point, pose, points_[p]);
    if (want_intrinsics) d_intrinsics *= inv_sigma_[p];
    if (loss_) {
      WriteJacobians<3>(p, model, d_pose, pose_chain, want_intrinsics ? &d_intrinsics : nullptr, jacobians);
    } else {
      WriteJacobians<2>(p, model.topRows<2>(), d_pose, pose_chain, want_intrinsics ? &d_intrinsics : nullptr,
                        jacobians);
    }
  }
  return true;
}

void ReprojectionCost::ZeroPoint(int p, double* r, double** jacobians) const {
  const int rows_per_point = loss_ ? 3 : 2;
  std::fill(r, r + rows_per_point, 0.0);
  if (!jacobians) return;
  const int num_pose_blocks = pose_blocks_;
  for (int b = 0; b < num_pose_blocks + (refine_intrinsics_ ? 1 : 0); ++b) {
    if (!jacobians[b]) continue;
    const int size = b == clock_block_ ? 2 : b < num_pose_blocks ? 7 : kIntrinsicsBlockSize;
    std::fill(jacobians[b] + rows_per_point * p * size, jacobians[b] + rows_per_point * (p + 1) * size, 0.0);
  }
}

template <int kRows>
void ReprojectionCost::WriteJacobians(int p,
                                      const Eigen::Matrix<double, kRows, 2>& model,
                                      const Eigen::Matrix<double, 2, 7>& d_pose,
                                      const PoseJacobian* chain,
                                      const Eigen::Matrix<double, 2, kIntrinsicsBlockSize>* d_intrinsics,
                                      double** jacobians) const {
  const Eigen::Matrix<double, kRows, 7> d_r = model * d_pose;
  for (int b = 0; b < pose_blocks_; ++b) {
    if (!jacobians[b]) continue;
    if (b == clock_block_) {
      Eigen::Map<Eigen::Matrix<double, kRows, 2, Eigen::RowMajor>>(jacobians[b] + 2 * kRows * p) =
          d_r * chain[b].leftCols<2>();
      continue;
    }
    Eigen::Map<Eigen::Matrix<double, kRows, 7, Eigen::RowMajor>>(jacobians[b] + 7 * kRows * p) =
        d_r * chain[b];
  }
  if (d_intrinsics) {
    Eigen::Map<Eigen::Matrix<double, kRows, kIntrinsicsBlockSize, Eigen::RowMajor>>(
        jacobians[pose_blocks_] + kIntrinsicsBlockSize * kRows * p) = model * *d_intrinsics;
  }
}

}  // namespace cellcal
