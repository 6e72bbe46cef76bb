// Implementation of the pose-block derivatives (see pose_jacobians.h). Every formula differentiates exactly
// what pose_block.h evaluates through Ceres' QuaternionProduct and UnitQuaternionRotatePoint.
#include "problems/pose_jacobians.h"

#include "problems/pose_block.h"

namespace cellcal {

// UnitQuaternionRotatePoint(q, p) = p + 2 q0 (v x p) + 2 (v (v.p) - p |v|^2), v = q[1..3].
Eigen::Matrix3d RotationMatrixOfBlock(const double* q) {
  const Eigen::Vector3d v(q[1], q[2], q[3]);
  return Eigen::Matrix3d::Identity() + 2.0 * q[0] * CrossProductMatrix(v) +
         2.0 * (v * v.transpose() - v.squaredNorm() * Eigen::Matrix3d::Identity());
}

void ComposePosesWithJacobians(
    const double* a, const double* b, double* out, PoseJacobian* da, PoseJacobian* db) {
  ComposePoses(a, b, out);
  da->setZero(), db->setZero();
  // QuaternionProduct z = x y: dz/dx multiplies by y from the right, dz/dy by x from the left.
  da->topLeftCorner<4, 4>() << b[0], -b[1], -b[2], -b[3], b[1], b[0], b[3], -b[2], b[2], -b[3], b[0], b[1],
      b[3], b[2], -b[1], b[0];
  db->topLeftCorner<4, 4>() << a[0], -a[1], -a[2], -a[3], a[1], a[0], -a[3], a[2], a[2], a[3], a[0], -a[1],
      a[3], -a[2], a[1], a[0];
  // t = R(qa) tb + ta
  da->block<3, 4>(4, 0) = RotatedPointJacobian(a, Eigen::Vector3d(b[4], b[5], b[6]));
  da->block<3, 3>(4, 4).setIdentity();
  db->block<3, 3>(4, 4) = RotationMatrixOfBlock(a);
}

void InvertPoseWithJacobian(const double* a, double* out, PoseJacobian* da) {
  InvertPose(a, out);
  da->setZero();
  const Eigen::Vector4d conj(1, -1, -1, -1);
  da->topLeftCorner<4, 4>() = conj.asDiagonal();
  // t' = -R(q') ta, q' = conj(qa)
  da->block<3, 4>(4, 0) = -RotatedPointJacobian(out, Eigen::Vector3d(a[4], a[5], a[6])) * conj.asDiagonal();
  da->block<3, 3>(4, 4) = -RotationMatrixOfBlock(out);
}

}  // namespace cellcal
