// The parameter block of a pose in the Ceres problems: 7 doubles, pose[0..3] the quaternion (w, x, y, z) of
// Ceres' QuaternionManifold, pose[4..6] the translation in metres. Templated helpers compose, invert and
// apply such blocks, for doubles and Ceres jets alike.
#pragma once

#include <ceres/rotation.h>

#include <array>

#include "problems/geometry.h"

namespace cellcal {

constexpr int kPoseBlockSize = 7;
using PoseBlock = std::array<double, kPoseBlockSize>;

inline PoseBlock ToBlock(const Pose& p) {
  const Eigen::Quaterniond q = p.rotation.normalized();
  return {q.w(), q.x(), q.y(), q.z(), p.translation.x(), p.translation.y(), p.translation.z()};
}

inline Pose FromBlock(const double* b) {
  return Pose(Eigen::Quaterniond(b[0], b[1], b[2], b[3]), Eigen::Vector3d(b[4], b[5], b[6]));
}

// out = a * b (both a_from_x, x_from_b style: out = a_from_b).
template <typename T>
void ComposePoses(const T* a, const T* b, T* out) {
  T q[4];
  ceres::QuaternionProduct(a, b, q);
  T t[3];
  ceres::UnitQuaternionRotatePoint(a, b + 4, t);
  for (int i = 0; i < 4; ++i) out[i] = q[i];
  for (int i = 0; i < 3; ++i) out[4 + i] = t[i] + a[4 + i];
}

template <typename T>
void InvertPose(const T* a, T* out) {
  out[0] = a[0];
  out[1] = -a[1];
  out[2] = -a[2];
  out[3] = -a[3];
  T t[3];
  ceres::UnitQuaternionRotatePoint(out, a + 4, t);
  for (int i = 0; i < 3; ++i) out[4 + i] = -t[i];
}

template <typename T>
void TransformPoint(const T* pose, const T* p, T* out) {
  ceres::UnitQuaternionRotatePoint(pose, p, out);
  for (int i = 0; i < 3; ++i) out[i] += pose[4 + i];
}

}  // namespace cellcal
