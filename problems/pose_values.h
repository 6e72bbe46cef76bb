// A robot's reported pose as the numbers a controller writes: translation in the declared length unit,
// rotation in the declared convention (quaternion in either order, rotation vector, Euler angles), and the
// declared direction (world_from_flange, or its inverse). Reading and writing such numbers happens here and
// nowhere else, so the convention checks can read the same numbers under another convention.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "problems/cell.h"

namespace cellcal {

// A written quaternion may be off unit norm by this much (rounding in a printout of 6 decimals), no more.
constexpr double kQuaternionNormTolerance = 1e-4;

const char* RotationTypeName(RotationType type);

// The rotation the values stand for under a convention; nullopt with `error` set when they are not a
// rotation.
std::optional<Eigen::Quaterniond> RotationFromValues(const RotationConvention& convention,
                                                     const double* values,
                                                     std::string* error);
// The values a convention writes for a rotation (3 or 4 of them).
std::vector<double> ValuesFromRotation(const RotationConvention& convention,
                                       const Eigen::Quaterniond& rotation);

// world_from_flange from the numbers of snapshots.csv (tx, ty, tz, r1..) under the robot's declared
// conventions; nullopt with `error` set when they are not a pose.
std::optional<Pose> PoseFromReportedValues(const Robot& robot,
                                           const std::vector<double>& values,
                                           std::string* error);
// The numbers snapshots.csv holds for world_from_flange under the robot's declared conventions.
std::vector<double> ReportedValuesFromPose(const Robot& robot, const Pose& world_from_flange);

}  // namespace cellcal
