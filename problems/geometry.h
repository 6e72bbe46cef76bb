// Rigid transforms and rotation conventions of the cell model. A Pose named a_from_b maps a point expressed
// in frame b into frame a (p_in_a = a_from_b * p_in_b). Every rotation convention a dataset may declare
// (quaternion in either order, rotation vector, Euler angles of any axis sequence, intrinsic or extrinsic) is
// converted here and nowhere else; docs/conventions.md is the written form of this file.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

namespace cellcal {

using Vector6d = Eigen::Matrix<double, 6, 1>;

struct Pose {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  // metres

  Pose() = default;
  Pose(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) : rotation(q.normalized()), translation(t) {}
  Pose(const Eigen::Matrix3d& r, const Eigen::Vector3d& t)
      : rotation(Eigen::Quaterniond(r).normalized()), translation(t) {}

  static Pose Identity() { return Pose(); }
  Pose Inverse() const {
    const Eigen::Quaterniond inv = rotation.conjugate();
    return Pose(inv, -(inv * translation));
  }
  Pose operator*(const Pose& other) const {
    return Pose(rotation * other.rotation, rotation * other.translation + translation);
  }
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return rotation * p + translation; }
  Eigen::Matrix4d Matrix() const;
};

// Small perturbations: [rotation vector (rad); translation (m)], applied on the right (in the child frame):
// Exp(delta) = Pose(AngleAxis(delta.head<3>()), delta.tail<3>()), and pose * Exp(delta) perturbs `pose`.
Pose ExpPose(const Vector6d& delta);
Vector6d LogPose(const Pose& pose);

// Rotation angle of `rotation` in radians, in [0, pi].
double RotationAngle(const Eigen::Quaterniond& rotation);

// Rotation vector (axis times angle, radians) <-> quaternion.
Eigen::Quaterniond QuaternionFromRotationVector(const Eigen::Vector3d& rotation_vector_rad);
Eigen::Vector3d RotationVectorFromQuaternion(const Eigen::Quaterniond& q);

// Euler angles. `sequence` is three axis letters from X, Y, Z (consecutive letters differ: "ZYX", "XYZ",
// "ZYZ"...). Intrinsic (rotating axes): R = R_s0(a0) * R_s1(a1) * R_s2(a2). Extrinsic (fixed axes, first
// rotation about s0): R = R_s2(a2) * R_s1(a1) * R_s0(a0). So KUKA A,B,C is sequence ZYX intrinsic, Fanuc
// W,P,R is XYZ extrinsic.
enum class EulerFrame { kIntrinsic, kExtrinsic };
bool IsValidEulerSequence(const std::string& sequence);
Eigen::Quaterniond QuaternionFromEuler(const std::string& sequence,
                                       EulerFrame frame,
                                       const Eigen::Vector3d& angles_rad);
// Angles (radians) of `q` for intrinsic ZYX (yaw, pitch, roll; KUKA A, B, C), pitch in [-pi/2, pi/2].
Eigen::Vector3d EulerZyxIntrinsicFromQuaternion(const Eigen::Quaterniond& q);
// Angles (radians) of `q` for any valid sequence and frame: QuaternionFromEuler(s, f, EulerFromQuaternion(s,
// f, q)) == q.
Eigen::Vector3d EulerFromQuaternion(const std::string& sequence,
                                    EulerFrame frame,
                                    const Eigen::Quaterniond& q);

constexpr double kPi = 3.14159265358979323846;
constexpr double DegToRad(double deg) { return deg * kPi / 180.0; }
constexpr double RadToDeg(double rad) { return rad * 180.0 / kPi; }

// Pose of a camera at `position` whose optical axis (+z) points at `look_at`; +x is chosen perpendicular to
// `up` so that image y points as close to -up as possible, then rolled by `roll_rad` about the optical axis.
Pose LookAt(const Eigen::Vector3d& position,
            const Eigen::Vector3d& look_at,
            const Eigen::Vector3d& up,
            double roll_rad = 0.0);

}  // namespace cellcal
