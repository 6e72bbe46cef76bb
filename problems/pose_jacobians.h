// The derivatives of the pose-block helpers of pose_block.h (ComposePoses, InvertPose, TransformPoint), by
// hand, for the analytic reprojection cost. They are taken in the block's 7 ambient values (quaternion w, x,
// y, z, translation), as Ceres wants them from a cost function and as automatic differentiation of the
// templated helpers gives them; the manifold (manifolds.h) maps them to the tangent. The quaternion need not
// be of unit norm: the helpers are polynomials in its four values and these are their exact derivatives.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace cellcal {

using PoseJacobian = Eigen::Matrix<double, 7, 7>;

// The matrix of p -> ceres::UnitQuaternionRotatePoint(q, p), q = pose[0..3]: d TransformPoint / d point.
Eigen::Matrix3d RotationMatrixOfBlock(const double* pose);

// The cross-product matrix of v.
inline Eigen::Matrix3d CrossProductMatrix(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

// d ceres::UnitQuaternionRotatePoint(q, p) / d q (the four quaternion values), q = pose[0..3]. Inline, as
// the next one: they run once per point.
inline Eigen::Matrix<double, 3, 4> RotatedPointJacobian(const double* q, const Eigen::Vector3d& p) {
  const Eigen::Vector3d v(q[1], q[2], q[3]);
  Eigen::Matrix<double, 3, 4> d;
  d.col(0) = 2.0 * v.cross(p);
  d.rightCols<3>() = 2.0 * (-q[0] * CrossProductMatrix(p) + v.dot(p) * Eigen::Matrix3d::Identity() +
                            v * p.transpose() - 2.0 * p * v.transpose());
  return d;
}

// d f / d pose (7 values) for f of TransformPoint(pose, p), from d_f = d f / d TransformPoint (rows x 3):
// the chain rule through d TransformPoint / d pose = [RotatedPointJacobian, identity].
template <int kRows>
Eigen::Matrix<double, kRows, 7> ThroughTransformPoint(const Eigen::Matrix<double, kRows, 3>& d_f,
                                                      const double* pose,
                                                      const Eigen::Vector3d& p) {
  Eigen::Matrix<double, kRows, 7> d;
  d.template leftCols<4>() = d_f * RotatedPointJacobian(pose, p);
  d.template rightCols<3>() = d_f;
  return d;
}

// ComposePoses(a, b, out) with d out / d a and d out / d b.
void ComposePosesWithJacobians(
    const double* a, const double* b, double* out, PoseJacobian* da, PoseJacobian* db);

// InvertPose(a, out) with d out / d a.
void InvertPoseWithJacobian(const double* a, double* out, PoseJacobian* da);

}  // namespace cellcal
