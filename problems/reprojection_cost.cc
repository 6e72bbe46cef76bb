// Implementation of the analytic reprojection cost (see reprojection_cost.h). Every formula differentiates
// exactly what the templated reference evaluates: Ceres' QuaternionProduct and UnitQuaternionRotatePoint (a
// polynomial in the quaternion's four values, so the derivative is taken in the 7-value ambient block as
// automatic differentiation takes it) and ProjectPoint of camera_model.h.
#include "problems/reprojection_cost.h"

#include <ceres/jet.h>
#include <glog/logging.h>

#include <Eigen/Core>
#include <cmath>

#include "problems/pose_block.h"

namespace cellcal {
namespace {

using Mat3 = Eigen::Matrix3d;
using Mat34 = Eigen::Matrix<double, 3, 4>;
using Mat7 = Eigen::Matrix<double, 7, 7>;
using Vec3 = Eigen::Vector3d;

Mat3 Skew(const Vec3& v) {
  Mat3 s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

// UnitQuaternionRotatePoint(q, p) = p + 2 q0 (v x p) + 2 (v (v.p) - p |v|^2), v = q[1..3]: its matrix in p.
Mat3 RotationMatrix(const double* q) {
  const Vec3 v(q[1], q[2], q[3]);
  return Mat3::Identity() + 2.0 * q[0] * Skew(v) +
         2.0 * (v * v.transpose() - v.squaredNorm() * Mat3::Identity());
}

// Its derivative in the four quaternion values at point p.
Mat34 RotationDerivative(const double* q, const Vec3& p) {
  const Vec3 v(q[1], q[2], q[3]);
  Mat34 d;
  d.col(0) = 2.0 * v.cross(p);
  d.rightCols<3>() =
      2.0 * (-q[0] * Skew(p) + v.dot(p) * Mat3::Identity() + v * p.transpose() - 2.0 * p * v.transpose());
  return d;
}

// out = a * b, with d out / d a and d out / d b (7x7 each).
void Compose(const double* a, const double* b, double* out, Mat7* da, Mat7* db) {
  ComposePoses(a, b, out);
  da->setZero(), db->setZero();
  // QuaternionProduct z = x y: dz/dx multiplies by y from the right, dz/dy by x from the left.
  da->topLeftCorner<4, 4>() << b[0], -b[1], -b[2], -b[3], b[1], b[0], b[3], -b[2], b[2], -b[3], b[0], b[1],
      b[3], b[2], -b[1], b[0];
  db->topLeftCorner<4, 4>() << a[0], -a[1], -a[2], -a[3], a[1], a[0], -a[3], a[2], a[2], a[3], a[0], -a[1],
      a[3], -a[2], a[1], a[0];
  // t = R(qa) tb + ta
  da->block<3, 4>(4, 0) = RotationDerivative(a, Vec3(b[4], b[5], b[6]));
  da->block<3, 3>(4, 4) = Mat3::Identity();
  db->block<3, 3>(4, 4) = RotationMatrix(a);
}

// out = a^-1, with d out / d a.
void Invert(const double* a, double* out, Mat7* da) {
  InvertPose(a, out);
  da->setZero();
  const Eigen::Vector4d conj(1, -1, -1, -1);
  da->topLeftCorner<4, 4>() = conj.asDiagonal();
  // t' = -R(q') ta, q' = conj(qa)
  da->block<3, 4>(4, 0) = -RotationDerivative(out, Vec3(a[4], a[5], a[6])) * conj.asDiagonal();
  da->block<3, 3>(4, 4) = -RotationMatrix(out);
}

// The tilted-sensor stage of ProjectPoint (14 coefficients), differentiated by a 4-dimensional jet: its
// value and d (x, y)_tilted / d (xd, yd, tau_x, tau_y).
void Tilt(double xd, double yd, double tau_x, double tau_y, double* out, Eigen::Matrix<double, 2, 4>* d) {
  using J = ceres::Jet<double, 4>;
  J x(xd, 0), y(yd, 1);
  TiltPoint(J(tau_x, 2), J(tau_y, 3), &x, &y);
  out[0] = x.a, out[1] = y.a;
  d->row(0) = x.v.transpose();
  d->row(1) = y.v.transpose();
}

}  // namespace

ReprojectionCost::ReprojectionCost(int camera_blocks,
                                   int target_blocks,
                                   bool refine_intrinsics,
                                   const CameraIntrinsics& intrinsics,
                                   const std::vector<double>& sigmas_px,
                                   std::vector<Eigen::Vector3d> points_in_target,
                                   std::vector<Eigen::Vector2d> observed_px,
                                   std::shared_ptr<const ceres::LossFunction> loss)
    : camera_blocks_(camera_blocks),
      target_blocks_(target_blocks),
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
  for (double s : sigmas_px) inv_sigma_.push_back(1.0 / s);
  set_num_residuals((loss_ ? 3 : 2) * static_cast<int>(points_.size()));
  for (int i = 0; i < camera_blocks + target_blocks; ++i) mutable_parameter_block_sizes()->push_back(7);
  if (refine_intrinsics) mutable_parameter_block_sizes()->push_back(18);
}

bool ReprojectionCost::Evaluate(double const* const* parameters,
                                double* residuals,
                                double** jacobians) const {
  const int num_pose_blocks = camera_blocks_ + target_blocks_;
  // The chain: camera_from_target = (world_from_camera)^-1 world_from_target, and its Jacobian in every
  // pose block (chain[i]).
  double world_from_camera[7], world_from_target[7], camera_from_world[7], camera_from_target[7];
  Mat7 chain[4];
  Mat7 d_cam_mount, d_cam_frame, d_tgt_mount, d_tgt_frame, d_inverse, d_left, d_right;
  if (camera_blocks_ == 1) {
    for (int i = 0; i < 7; ++i) world_from_camera[i] = parameters[0][i];
  } else {
    Compose(parameters[0], parameters[1], world_from_camera, &d_cam_mount, &d_cam_frame);
  }
  const double* const* target = parameters + camera_blocks_;
  if (target_blocks_ == 1) {
    for (int i = 0; i < 7; ++i) world_from_target[i] = target[0][i];
  } else {
    Compose(target[0], target[1], world_from_target, &d_tgt_mount, &d_tgt_frame);
  }
  Invert(world_from_camera, camera_from_world, &d_inverse);
  Compose(camera_from_world, world_from_target, camera_from_target, &d_left, &d_right);
  const bool want_jacobians = jacobians != nullptr;
  if (want_jacobians) {
    const Mat7 d_world_from_camera = d_left * d_inverse;
    if (camera_blocks_ == 1) {
      chain[0] = d_world_from_camera;
    } else {
      chain[0] = d_world_from_camera * d_cam_mount;
      chain[1] = d_world_from_camera * d_cam_frame;
    }
    if (target_blocks_ == 1) {
      chain[camera_blocks_] = d_right;
    } else {
      chain[camera_blocks_] = d_right * d_tgt_mount;
      chain[camera_blocks_ + 1] = d_right * d_tgt_frame;
    }
  }
  const double* fc = refine_intrinsics_ ? parameters[num_pose_blocks] : focal_center_;
  const double* dist = refine_intrinsics_ ? parameters[num_pose_blocks] + 4 : distortion_;
  double k[14] = {};
  for (int i = 0; i < num_distortion_; ++i) k[i] = dist[i];
  const Mat3 rotation = RotationMatrix(camera_from_target);
  const Vec3 translation(camera_from_target[4], camera_from_target[5], camera_from_target[6]);
  const int n = static_cast<int>(points_.size());
  const int rows_per_point = loss_ ? 3 : 2;
  for (int p = 0; p < n; ++p) {
    double* r = residuals + rows_per_point * p;
    const Vec3 pc = rotation * points_[p] + translation;
    auto zero_rows = [&] {
      std::fill(r, r + rows_per_point, 0.0);
      if (!want_jacobians) return;
      for (int b = 0; b < num_pose_blocks + (refine_intrinsics_ ? 1 : 0); ++b) {
        if (!jacobians[b]) continue;
        const int size = b < num_pose_blocks ? 7 : 18;
        std::fill(jacobians[b] + rows_per_point * p * size, jacobians[b] + rows_per_point * (p + 1) * size,
                  0.0);
      }
    };
    // Behind the camera: no information about this point here, as the reference has it.
    if (!(pc.z() > 0)) {
      zero_rows();
      continue;
    }
    const double x = pc.x() / pc.z(), y = pc.y() / pc.z();
    const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
    const double num = 1 + k[0] * r2 + k[1] * r4 + k[4] * r6;
    const double den = 1 + k[5] * r2 + k[6] * r4 + k[7] * r6;
    const double radial = num / den;
    double xd = x * radial + 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x) + k[8] * r2 + k[9] * r4;
    double yd = y * radial + k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y + k[10] * r2 + k[11] * r4;
    Eigen::Matrix<double, 2, 4> d_tilt;
    if (num_distortion_ == 14) {
      double t[2];
      Tilt(xd, yd, k[12], k[13], t, &d_tilt);
      xd = t[0], yd = t[1];
    }
    const double e0 = (fc[0] * xd + fc[2] - observed_[p].x()) * inv_sigma_[p];
    const double e1 = (fc[1] * yd + fc[3] - observed_[p].y()) * inv_sigma_[p];
    // Per-point robust loss: residual f e with f = sqrt(rho(s) / s), so that the cost is rho(s) / 2. As its
    // Jacobian, the model of Ceres' loss on a point (which takes rho'' as 0 for Huber and Cauchy): with
    // n = e / |e|, rows A de, A = (rho' / f) n n^T + sqrt(rho') (1 - n n^T), and a third row c n^T de with
    // residual 0 and c^2 = rho' - (rho' / f)^2: the gradient A^T f e = rho' e is exact and the curvature is
    // rho' J^T J in every direction (two rows could not hold it along the error as well).
    double f = 1;
    Eigen::Matrix<double, 3, 2> model = Eigen::Matrix<double, 3, 2>::Zero();
    model.topRows<2>().setIdentity();
    if (loss_) {
      const double s = e0 * e0 + e1 * e1;
      double rho[3];
      loss_->Evaluate(s, rho);
      const double root = std::sqrt(rho[1]);
      if (s > 1e-300 && rho[0] > 0) {
        f = std::sqrt(rho[0] / s);
        const Eigen::Vector2d n = Eigen::Vector2d(e0, e1) / std::sqrt(s);
        const double along = rho[1] / f;
        model.topRows<2>() = root * Eigen::Matrix2d::Identity() + (along - root) * n * n.transpose();
        model.row(2) = std::sqrt(std::max(0.0, rho[1] - along * along)) * n.transpose();
      } else {
        f = root;  // rho(s) ~ rho'(0) s near 0
        model.topRows<2>() *= root;
      }
    }
    r[0] = f * e0;
    r[1] = f * e1;
    if (loss_) r[2] = 0;
    if (!want_jacobians) continue;
    // d (xd, yd) / d (x, y), before the tilt.
    const double dradial =
        ((k[0] + 2 * k[1] * r2 + 3 * k[4] * r4) * den - num * (k[5] + 2 * k[6] * r2 + 3 * k[7] * r4)) /
        (den * den);  // d radial / d r2
    Eigen::Matrix2d d_distort;
    d_distort(0, 0) =
        radial + 2 * x * x * dradial + 2 * k[2] * y + 6 * k[3] * x + 2 * k[8] * x + 4 * k[9] * r2 * x;
    d_distort(0, 1) = 2 * x * y * dradial + 2 * k[2] * x + 2 * k[3] * y + 2 * k[8] * y + 4 * k[9] * r2 * y;
    d_distort(1, 0) = 2 * x * y * dradial + 2 * k[2] * x + 2 * k[3] * y + 2 * k[10] * x + 4 * k[11] * r2 * x;
    d_distort(1, 1) =
        radial + 2 * y * y * dradial + 6 * k[2] * y + 2 * k[3] * x + 2 * k[10] * y + 4 * k[11] * r2 * y;
    if (num_distortion_ == 14) d_distort = d_tilt.leftCols<2>() * d_distort;
    const double iz = 1.0 / pc.z();
    Eigen::Matrix<double, 2, 3> d_pc;
    d_pc << iz, 0, -x * iz, 0, iz, -y * iz;
    // d (xd, yd) / d camera_from_target's 7 values.
    Eigen::Matrix<double, 2, 7> d_pose;
    const Eigen::Matrix<double, 2, 3> d_point = d_distort * d_pc;
    d_pose.leftCols<4>() = d_point * RotationDerivative(camera_from_target, points_[p]);
    d_pose.rightCols<3>() = d_point;
    // d (xd, yd) / d the intrinsics block.
    Eigen::Matrix<double, 2, 18> d_intrinsics;
    if (refine_intrinsics_ && jacobians[num_pose_blocks]) {
      d_intrinsics.setZero();
      d_intrinsics.leftCols<4>() << xd, 0, 1, 0, 0, yd, 0, 1;
      Eigen::Matrix<double, 2, 14> d_k = Eigen::Matrix<double, 2, 14>::Zero();
      const double iden = 1.0 / den;
      d_k(0, 0) = x * r2 * iden, d_k(1, 0) = y * r2 * iden;
      d_k(0, 1) = x * r4 * iden, d_k(1, 1) = y * r4 * iden;
      d_k(0, 2) = 2 * x * y, d_k(1, 2) = r2 + 2 * y * y;
      d_k(0, 3) = r2 + 2 * x * x, d_k(1, 3) = 2 * x * y;
      d_k(0, 4) = x * r6 * iden, d_k(1, 4) = y * r6 * iden;
      const double q = radial * iden;  // d radial / d den = -num / den^2
      d_k(0, 5) = -x * q * r2, d_k(1, 5) = -y * q * r2;
      d_k(0, 6) = -x * q * r4, d_k(1, 6) = -y * q * r4;
      d_k(0, 7) = -x * q * r6, d_k(1, 7) = -y * q * r6;
      d_k(0, 8) = r2, d_k(0, 9) = r4, d_k(1, 10) = r2, d_k(1, 11) = r4;
      if (num_distortion_ == 14) {
        const Eigen::Matrix<double, 2, 12> before = d_tilt.leftCols<2>() * d_k.leftCols<12>();
        d_k.leftCols<12>() = before;
        d_k.rightCols<2>() = d_tilt.rightCols<2>();
      }
      // Focal lengths scale the coefficients' effect.
      d_intrinsics.middleCols(4, num_distortion_) =
          Eigen::Vector2d(fc[0], fc[1]).asDiagonal() * d_k.leftCols(num_distortion_);
    }
    // The residual rows: the model (rows x 2) times the whitened pixel derivative (px in xd, yd).
    const Eigen::Matrix2d d_pixel = (Eigen::Vector2d(fc[0], fc[1]) * inv_sigma_[p]).asDiagonal();
    auto write = [&](const auto& rows) {
      constexpr int kRows = std::decay_t<decltype(rows)>::RowsAtCompileTime;
      const Eigen::Matrix<double, kRows, 7> d_r = (rows * d_pixel) * d_pose;
      for (int b = 0; b < num_pose_blocks; ++b) {
        if (!jacobians[b]) continue;
        Eigen::Map<Eigen::Matrix<double, kRows, 7, Eigen::RowMajor>>(jacobians[b] + 7 * kRows * p) =
            d_r * chain[b];
      }
      if (refine_intrinsics_ && jacobians[num_pose_blocks]) {
        Eigen::Map<Eigen::Matrix<double, kRows, 18, Eigen::RowMajor>> ji(jacobians[num_pose_blocks] +
                                                                         18 * kRows * p);
        ji = rows * (d_intrinsics * inv_sigma_[p]);
      }
    };
    if (loss_) {
      write(model);
    } else {
      write(Eigen::Matrix2d(model.topRows<2>()));
    }
  }
  return true;
}

}  // namespace cellcal
