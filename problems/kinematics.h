// A serial arm's kinematic model: the flange pose in the robot base as a function of the joint angles,
// through Denavit-Hartenberg parameters in the standard convention (link i: Rz(theta_i) Tz(d_i) Tx(a_i)
// Rx(alpha_i), as Universal Robots publish theirs) or the modified one (Craig: Rx(alpha_{i-1}) Tx(a_{i-1})
// Rz(theta_i) Tz(d_i), as Franka publish theirs), theta_i = q_i + theta_offset_i, every joint revolute. The
// chain is world_from_flange(q) = world_from_base * link_1(q_1) * ... * link_n(q_n) * last_from_flange.
// Templated on the scalar, so that Ceres differentiates it in the joint angles and in the parameters
// (docs/kinematics.md).
#pragma once

#include <ceres/rotation.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "problems/geometry.h"
#include "problems/pose_block.h"

namespace cellcal {

enum class DhConvention { kStandard, kModified };

// One revolute joint's parameters: lengths in metres, angles in radians.
struct DhJoint {
  std::string name;
  double a_m = 0;
  double alpha_rad = 0;
  double d_m = 0;
  double theta_offset_rad = 0;  // added to the joint angle: the angle at which the link is in its DH frame
  // Which of the four parameters (a, alpha, d, theta offset) the user asks to estimate; none given: the
  // engine's minimal identifiable set (kinematic_identifiability.h).
  std::optional<std::array<bool, 4>> estimate;
  // Prior 1-sigma of each parameter's correction (m for a and d, rad for alpha and theta offset); 0: none.
  std::array<double, 4> prior_sigma{};
};

constexpr int kDhParametersPerJoint = 4;  // a (m), alpha (rad), d (m), theta offset (rad), in that order
// The parameters' names in that order, as cell.yaml's `estimate` and the results spell them.
inline const std::array<const char*, 4> kDhParameterNames = {"a", "alpha", "d", "theta_offset"};
// Whether parameter p (in that order) is a length (m) rather than an angle (rad).
constexpr bool IsDhLength(int p) { return p == 0 || p == 2; }

struct KinematicModel {
  DhConvention convention = DhConvention::kStandard;
  std::vector<DhJoint> joints;
  Pose world_from_base;   // where the model's base frame is in the robot's world (identity by default)
  Pose last_from_flange;  // the flange in the last link's frame (identity by default)

  int num_joints() const { return static_cast<int>(joints.size()); }
  // Every joint's parameters, kDhParametersPerJoint each in the order above.
  std::vector<double> DhParameters() const;
  // "JOINT.a", "JOINT.alpha", "JOINT.d", "JOINT.theta_offset" of parameter i of DhParameters().
  std::string ParameterName(int i) const;
  // The same with its unit, as results and truth files label it: JOINT.a_m, JOINT.alpha_rad, JOINT.d_m,
  // JOINT.theta_offset_rad.
  std::string ParameterLabel(int i) const;
  // Every parameter by its label.
  std::map<std::string, double> LabelledParameters() const;
  // The model with DhParameters() replaced by `dh`.
  KinematicModel WithParameters(const std::vector<double>& dh) const;
};

// The 7-value pose block (pose_block.h) of one link's transform, parent_from_child, for the joint's
// parameters dh (a, alpha, d, theta offset) at joint angle q (rad).
template <typename T>
void DhLinkBlock(DhConvention convention, const T* dh, const T& q, T* out) {
  using std::cos;
  using std::sin;
  const T& a = dh[0];
  const T& alpha = dh[1];
  const T& d = dh[2];
  const T theta = q + dh[3];
  const T z_turn[4] = {cos(theta / 2.0), T(0.0), T(0.0), sin(theta / 2.0)};
  const T x_turn[4] = {cos(alpha / 2.0), sin(alpha / 2.0), T(0.0), T(0.0)};
  if (convention == DhConvention::kStandard) {
    // Rz(theta) Tz(d) Tx(a) Rx(alpha): the rotation Rz Rx, the translation Rz (a, 0, d).
    ceres::QuaternionProduct(z_turn, x_turn, out);
    out[4] = a * cos(theta);
    out[5] = a * sin(theta);
    out[6] = d;
  } else {
    // Rx(alpha) Tx(a) Rz(theta) Tz(d): the rotation Rx Rz, the translation (a, 0, 0) + Rx (0, 0, d).
    ceres::QuaternionProduct(x_turn, z_turn, out);
    out[4] = a;
    out[5] = -d * sin(alpha);
    out[6] = d * cos(alpha);
  }
}

// world_from_flange as a pose block for joint angles q (rad, one per joint) and DH parameters dh
// (kDhParametersPerJoint per joint); the model gives the convention and the base and flange transforms.
template <typename T>
void FlangeBlock(const KinematicModel& model, const T* dh, const T* q, T* out) {
  const PoseBlock base = ToBlock(model.world_from_base), flange = ToBlock(model.last_from_flange);
  T pose[kPoseBlockSize], link[kPoseBlockSize], next[kPoseBlockSize];
  for (int i = 0; i < kPoseBlockSize; ++i) pose[i] = T(base[i]);
  for (int j = 0; j < model.num_joints(); ++j) {
    DhLinkBlock(model.convention, dh + kDhParametersPerJoint * j, q[j], link);
    ComposePoses(pose, link, next);
    std::copy(next, next + kPoseBlockSize, pose);
  }
  T tool[kPoseBlockSize];
  for (int i = 0; i < kPoseBlockSize; ++i) tool[i] = T(flange[i]);
  ComposePoses(pose, tool, out);
}

// The chain as a URDF writes it: n + 1 fixed transforms such that world_from_flange(q) = origin_0 Rz(q_1)
// origin_1 Rz(q_2) ... Rz(q_n) origin_n. origin_0 is the base with the first joint's part before its
// rotation, origin_i (0 < i < n) the rest of link i with link i+1's part before its rotation (standard DH:
// before = Rz(theta offset), after = Tz(d) Tx(a) Rx(alpha); modified: before = Rx(alpha) Tx(a) Rz(theta
// offset), after = Tz(d)), origin_n the last link's rest with the flange.
std::vector<Pose> JointOrigins(const KinematicModel& model);

// Universal Robots' published nominal DH table of the UR5e (standard convention, joints shoulder_pan,
// shoulder_lift, elbow, wrist_1, wrist_2, wrist_3), base and flange at the identity.
KinematicModel Ur5eModel();

// world_from_flange for joint angles q (rad) through the model's own parameters. Fails (CHECK) where q has
// not one angle per joint.
Pose ForwardKinematics(const KinematicModel& model, const std::vector<double>& q);

}  // namespace cellcal
