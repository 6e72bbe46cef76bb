// Implementation of the rotation conventions and small pose helpers declared in geometry.h.
#include "problems/geometry.h"

#include <cmath>

namespace cellcal {

Eigen::Matrix4d Pose::Matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = rotation.toRotationMatrix();
  m.topRightCorner<3, 1>() = translation;
  return m;
}

Eigen::Quaterniond QuaternionFromRotationVector(const Eigen::Vector3d& rv) {
  const double angle = rv.norm();
  if (angle < 1e-300) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, rv / angle));
}

Eigen::Vector3d RotationVectorFromQuaternion(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0) q.coeffs() *= -1.0;  // shortest rotation, angle in [0, pi]
  const double s = q.vec().norm();
  if (s < 1e-300) return Eigen::Vector3d::Zero();
  const double angle = 2.0 * std::atan2(s, q.w());
  return q.vec() * (angle / s);
}

double RotationAngle(const Eigen::Quaterniond& q) { return RotationVectorFromQuaternion(q).norm(); }

Pose ExpPose(const Vector6d& delta) {
  return Pose(QuaternionFromRotationVector(delta.head<3>()), delta.tail<3>());
}

Vector6d LogPose(const Pose& pose) {
  Vector6d out;
  out.head<3>() = RotationVectorFromQuaternion(pose.rotation);
  out.tail<3>() = pose.translation;
  return out;
}

namespace {
Eigen::Vector3d Axis(char c) {
  switch (c) {
    case 'X':
      return Eigen::Vector3d::UnitX();
    case 'Y':
      return Eigen::Vector3d::UnitY();
    default:
      return Eigen::Vector3d::UnitZ();
  }
}
}  // namespace

bool IsValidEulerSequence(const std::string& s) {
  if (s.size() != 3) return false;
  for (char c : s)
    if (c != 'X' && c != 'Y' && c != 'Z') return false;
  return s[0] != s[1] && s[1] != s[2];
}

Eigen::Quaterniond QuaternionFromEuler(const std::string& s, EulerFrame frame, const Eigen::Vector3d& a) {
  const Eigen::Quaterniond r0(Eigen::AngleAxisd(a[0], Axis(s[0])));
  const Eigen::Quaterniond r1(Eigen::AngleAxisd(a[1], Axis(s[1])));
  const Eigen::Quaterniond r2(Eigen::AngleAxisd(a[2], Axis(s[2])));
  const Eigen::Quaterniond q = frame == EulerFrame::kIntrinsic ? r0 * r1 * r2 : r2 * r1 * r0;
  return q.normalized();
}

Eigen::Vector3d EulerZyxIntrinsicFromQuaternion(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
  const double pitch = std::asin(std::max(-1.0, std::min(1.0, -r(2, 0))));
  const double yaw = std::atan2(r(1, 0), r(0, 0));
  const double roll = std::atan2(r(2, 1), r(2, 2));
  return Eigen::Vector3d(yaw, pitch, roll);
}

Eigen::Vector3d EulerFromQuaternion(const std::string& s, EulerFrame frame, const Eigen::Quaterniond& q) {
  if (s == "ZYX" && frame == EulerFrame::kIntrinsic) return EulerZyxIntrinsicFromQuaternion(q);
  if (s == "XYZ" && frame == EulerFrame::kExtrinsic) {
    const Eigen::Vector3d a = EulerZyxIntrinsicFromQuaternion(q);
    return Eigen::Vector3d(a[2], a[1], a[0]);
  }
  auto idx = [](char c) { return c == 'X' ? 0 : c == 'Y' ? 1 : 2; };
  const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
  // Eigen's eulerAngles(i, j, k) gives R = R_i(a0) R_j(a1) R_k(a2); an extrinsic sequence is the reversed
  // intrinsic one.
  if (frame == EulerFrame::kIntrinsic) return r.eulerAngles(idx(s[0]), idx(s[1]), idx(s[2]));
  const Eigen::Vector3d e = r.eulerAngles(idx(s[2]), idx(s[1]), idx(s[0]));
  return Eigen::Vector3d(e[2], e[1], e[0]);
}

Pose LookAt(const Eigen::Vector3d& position,
            const Eigen::Vector3d& look_at,
            const Eigen::Vector3d& up,
            double roll_rad) {
  const Eigen::Vector3d z = (look_at - position).normalized();
  Eigen::Vector3d x = z.cross(up);  // image x: right when up is up
  if (x.norm() < 1e-9) x = z.cross(Eigen::Vector3d::UnitX());
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  const Eigen::Matrix3d roll = Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return Pose(Eigen::Matrix3d(r * roll), position);
}

}  // namespace cellcal
