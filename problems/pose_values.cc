// Implementation of the reported pose values (see pose_values.h).
#include "problems/pose_values.h"

#include <cmath>

namespace cellcal {

const char* RotationTypeName(RotationType t) {
  switch (t) {
    case RotationType::kQuaternionWxyz:
      return "quaternion_wxyz";
    case RotationType::kQuaternionXyzw:
      return "quaternion_xyzw";
    case RotationType::kRotationVectorRad:
      return "rotation_vector_rad";
    case RotationType::kRotationVectorDeg:
      return "rotation_vector_deg";
    case RotationType::kEulerRad:
      return "euler_rad";
    case RotationType::kEulerDeg:
      return "euler_deg";
  }
  return "?";
}

std::optional<Eigen::Quaterniond> RotationFromValues(const RotationConvention& c,
                                                     const double* v,
                                                     std::string* error) {
  for (int i = 0; i < c.NumValues(); ++i)
    if (!std::isfinite(v[i])) {
      *error = "expected finite numbers";
      return std::nullopt;
    }
  std::optional<Eigen::Quaterniond> q;
  switch (c.type) {
    case RotationType::kQuaternionWxyz:
    case RotationType::kQuaternionXyzw: {
      const Eigen::Quaterniond raw = c.type == RotationType::kQuaternionWxyz
                                         ? Eigen::Quaterniond(v[0], v[1], v[2], v[3])
                                         : Eigen::Quaterniond(v[3], v[0], v[1], v[2]);
      const double n = raw.norm();
      // Controllers print 6 decimals or so: accept that, refuse real mistakes.
      if (!(std::abs(n - 1.0) <= kQuaternionNormTolerance)) {
        *error = "expected a unit quaternion (norm 1 within 1e-4), got norm " + std::to_string(n);
        return std::nullopt;
      }
      q = raw.normalized();
      break;
    }
    case RotationType::kRotationVectorRad:
    case RotationType::kRotationVectorDeg: {
      const double s = c.type == RotationType::kRotationVectorDeg ? DegToRad(1.0) : 1.0;
      const Eigen::Vector3d rv = Eigen::Vector3d(v[0], v[1], v[2]) * s;
      // Any angle is a rotation, but one of thousands of turns is a unit or a column mistake, and its norm
      // overflows long before that.
      if (!(rv.norm() <= 1e4)) {
        *error = "expected a rotation vector of a sensible angle, got one of norm " +
                 std::to_string(rv.norm()) + " rad";
        return std::nullopt;
      }
      q = QuaternionFromRotationVector(rv);
      break;
    }
    case RotationType::kEulerRad:
    case RotationType::kEulerDeg: {
      const double s = c.type == RotationType::kEulerDeg ? DegToRad(1.0) : 1.0;
      const Eigen::Vector3d a = Eigen::Vector3d(v[0], v[1], v[2]) * s;
      if (!(a.cwiseAbs().maxCoeff() <= 1e4)) {
        *error =
            "expected Euler angles of sensible size, got " + std::to_string(a.cwiseAbs().maxCoeff()) + " rad";
        return std::nullopt;
      }
      q = QuaternionFromEuler(c.euler_sequence, c.euler_frame, a);
      break;
    }
  }
  if (!q || !q->coeffs().allFinite()) {
    *error = "the values are not a rotation";
    return std::nullopt;
  }
  return q;
}

std::vector<double> ValuesFromRotation(const RotationConvention& c, const Eigen::Quaterniond& rotation) {
  const Eigen::Quaterniond q = rotation.normalized();
  switch (c.type) {
    case RotationType::kQuaternionWxyz:
      return {q.w(), q.x(), q.y(), q.z()};
    case RotationType::kQuaternionXyzw:
      return {q.x(), q.y(), q.z(), q.w()};
    case RotationType::kRotationVectorRad:
    case RotationType::kRotationVectorDeg: {
      Eigen::Vector3d rv = RotationVectorFromQuaternion(q);
      if (c.type == RotationType::kRotationVectorDeg) rv *= RadToDeg(1.0);
      return {rv[0], rv[1], rv[2]};
    }
    case RotationType::kEulerRad:
    case RotationType::kEulerDeg: {
      Eigen::Vector3d e = EulerFromQuaternion(c.euler_sequence, c.euler_frame, q);
      if (c.type == RotationType::kEulerDeg) e *= RadToDeg(1.0);
      return {e[0], e[1], e[2]};
    }
  }
  return {};
}

std::optional<Pose> PoseFromReportedValues(const Robot& robot,
                                           const std::vector<double>& v,
                                           std::string* error) {
  if (static_cast<int>(v.size()) != 3 + robot.pose_rotation.NumValues()) {
    *error = "expected " + std::to_string(3 + robot.pose_rotation.NumValues()) + " values";
    return std::nullopt;
  }
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(v[i]) || std::abs(v[i]) > 1e9) {
      *error = "expected a finite translation";
      return std::nullopt;
    }
  const auto q = RotationFromValues(robot.pose_rotation, v.data() + 3, error);
  if (!q) return std::nullopt;
  const Pose reported(*q, Eigen::Vector3d(v[0], v[1], v[2]) * MetresPerUnit(robot.pose_length_unit));
  return robot.pose_direction == PoseDirection::kWorldFromFlange ? reported : reported.Inverse();
}

std::vector<double> ReportedValuesFromPose(const Robot& robot, const Pose& world_from_flange) {
  const Pose p = robot.pose_direction == PoseDirection::kWorldFromFlange ? world_from_flange
                                                                         : world_from_flange.Inverse();
  const double unit = 1.0 / MetresPerUnit(robot.pose_length_unit);
  std::vector<double> out = {p.translation.x() * unit, p.translation.y() * unit, p.translation.z() * unit};
  const std::vector<double> r = ValuesFromRotation(robot.pose_rotation, p.rotation);
  out.insert(out.end(), r.begin(), r.end());
  return out;
}

}  // namespace cellcal
