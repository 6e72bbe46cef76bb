// Tests of the rotation conventions (quaternions, rotation vectors, Euler angles of every sequence) and
// poses.
#include "problems/geometry.h"

#include <gtest/gtest.h>

namespace cellcal {
namespace {

Eigen::Matrix3d Rx(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); }
Eigen::Matrix3d Ry(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }
Eigen::Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

TEST(Euler, KukaAbcIsIntrinsicZyx) {
  // KUKA A, B, C: rotate about Z by A, then about the new Y by B, then about the new X by C.
  const double a = 0.3, b = -0.7, c = 1.1;
  const Eigen::Matrix3d expected = Rz(a) * Ry(b) * Rx(c);
  const Eigen::Matrix3d got =
      QuaternionFromEuler("ZYX", EulerFrame::kIntrinsic, {a, b, c}).toRotationMatrix();
  EXPECT_LT((got - expected).norm(), 1e-12);
}

TEST(Euler, ExtrinsicIsReversedIntrinsic) {
  // Fixed-axis XYZ by (a, b, c) equals rotating-axis ZYX by (c, b, a).
  const Eigen::Vector3d ang(0.2, -0.4, 2.5);
  const auto e = QuaternionFromEuler("XYZ", EulerFrame::kExtrinsic, ang);
  const auto i = QuaternionFromEuler("ZYX", EulerFrame::kIntrinsic, {ang[2], ang[1], ang[0]});
  EXPECT_LT(RotationAngle(e.conjugate() * i), 1e-12);
  // And a fixed-axis rotation acts on world axes: first about X.
  const Eigen::Vector3d v(0.3, 0.5, -0.2);
  EXPECT_LT((e * v - Rz(ang[2]) * (Ry(ang[1]) * (Rx(ang[0]) * v))).norm(), 1e-12);
}

TEST(Euler, ProperEulerSequencesAndValidation) {
  EXPECT_TRUE(IsValidEulerSequence("ZYZ"));
  EXPECT_TRUE(IsValidEulerSequence("XYZ"));
  EXPECT_FALSE(IsValidEulerSequence("ZZY"));
  EXPECT_FALSE(IsValidEulerSequence("ZY"));
  EXPECT_FALSE(IsValidEulerSequence("zyx"));
  const auto q = QuaternionFromEuler("ZYZ", EulerFrame::kIntrinsic, {0.1, 0.2, 0.3});
  EXPECT_LT((q.toRotationMatrix() - Rz(0.1) * Ry(0.2) * Rz(0.3)).norm(), 1e-12);
}

TEST(Euler, ZyxRoundTrip) {
  for (const Eigen::Vector3d& a :
       {Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(-3.0, 1.2, 2.9), Eigen::Vector3d(2.0, -1.5, -0.5)}) {
    const auto q = QuaternionFromEuler("ZYX", EulerFrame::kIntrinsic, a);
    EXPECT_LT((EulerZyxIntrinsicFromQuaternion(q) - a).norm(), 1e-9) << a.transpose();
  }
}

TEST(RotationVector, RoundTripAndKnownValue) {
  const Eigen::Vector3d rv(0.0, 0.0, kPi / 2);
  const Eigen::Quaterniond q = QuaternionFromRotationVector(rv);
  EXPECT_LT((q * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-12);
  for (const Eigen::Vector3d& v :
       {Eigen::Vector3d(0.3, -0.2, 0.1), Eigen::Vector3d(2.0, 1.0, -1.5), Eigen::Vector3d(1e-9, 0, 0)})
    EXPECT_LT((RotationVectorFromQuaternion(QuaternionFromRotationVector(v)) - v).norm(), 1e-12);
  // The sign of the quaternion does not change the rotation vector.
  Eigen::Quaterniond neg = q;
  neg.coeffs() *= -1;
  EXPECT_LT((RotationVectorFromQuaternion(neg) - rv).norm(), 1e-12);
}

TEST(Pose, ComposeInverseAndExpLog) {
  const Pose a_from_b(QuaternionFromRotationVector({0.1, 0.5, -0.3}), Eigen::Vector3d(1, 2, 3));
  const Pose b_from_c(QuaternionFromRotationVector({-0.7, 0.2, 0.9}), Eigen::Vector3d(-0.5, 0.1, 0.4));
  const Eigen::Vector3d p_in_c(0.3, -0.2, 0.8);
  EXPECT_LT(((a_from_b * b_from_c) * p_in_c - a_from_b * (b_from_c * p_in_c)).norm(), 1e-12);
  EXPECT_LT(((a_from_b.Inverse() * a_from_b) * p_in_c - p_in_c).norm(), 1e-12);
  Vector6d d;
  d << 0.01, -0.02, 0.03, 0.001, 0.002, -0.003;
  EXPECT_LT((LogPose(ExpPose(d)) - d).norm(), 1e-12);
}

TEST(LookAt, OpticalAxisAndImageUp) {
  const Pose world_from_camera = LookAt({0, 0, 1}, {1, 0, 1}, Eigen::Vector3d::UnitZ());
  // Camera z towards the point, image y (down) along -world z, image x to the right (world -y).
  EXPECT_LT((world_from_camera.rotation * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitX()).norm(), 1e-12);
  EXPECT_LT((world_from_camera.rotation * Eigen::Vector3d::UnitY() + Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  EXPECT_LT((world_from_camera.rotation * Eigen::Vector3d::UnitX() + Eigen::Vector3d::UnitY()).norm(), 1e-12);
}

}  // namespace
}  // namespace cellcal
