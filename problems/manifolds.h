// The manifolds of the parameter blocks: a pose block (quaternion w, x, y, z and translation) with exactly
// known components held by the manifold rather than by a stiff weight, and an intrinsics block with held
// entries and, optionally, fx tied to fy at a fixed ratio (OpenCV's CALIB_FIX_ASPECT_RATIO) as an exact
// constraint.
#pragma once

#include <ceres/manifold.h>

#include <array>
#include <vector>

#include "problems/cell.h"

namespace cellcal {

// Which components of a pose block move: the rotation as a whole, and each translation axis.
struct PoseFreedom {
  bool rotation = true;
  std::array<bool, 3> translation = {true, true, true};
  int TangentSize() const;
  bool None() const { return TangentSize() == 0; }
  // The tangent's columns as axes of [rx, ry, rz, tx, ty, tz]: the rotation's three (Ceres' quaternion
  // tangent is half the rotation vector, in the parent frame), then the free translation axes.
  std::vector<int> Axes() const;
};

// A pose whose covariance (over [rotation (rad), translation (m)]) gives some components a variance of 0
// knows them exactly. The rotation is exact as a whole or not at all (the caller checks it).
PoseFreedom FreedomFromCovariance(const Matrix6d& covariance);

// A new manifold for a pose block with that freedom (at least one free component); the fully free one is
// Ceres' QuaternionManifold x EuclideanManifold<3>.
ceres::Manifold* NewPoseManifold(const PoseFreedom& freedom);

// The 18-entry intrinsics block ([fx, fy, cx, cy, 14 distortion coefficients]): `held` entries do not move;
// with an aspect ratio fx moves with fy (fx' - fx = ratio * (fy' - fy)) and is not a coordinate of the
// tangent.
class IntrinsicsManifold : public ceres::Manifold {
 public:
  IntrinsicsManifold(std::vector<int> held, bool tie_aspect_ratio, double ratio);
  int AmbientSize() const override { return 18; }
  int TangentSize() const override { return static_cast<int>(free_.size()); }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
  const std::vector<int>& free_entries() const { return free_; }

 private:
  std::vector<int> free_;  // the entries the tangent's coordinates move, ascending
  bool tie_;
  double ratio_;
};

}  // namespace cellcal
