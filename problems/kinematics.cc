// Implementation of the kinematic model's plain-value helpers (see kinematics.h).
#include "problems/kinematics.h"

#include <glog/logging.h>

namespace cellcal {

std::vector<double> KinematicModel::DhParameters() const {
  std::vector<double> out;
  out.reserve(kDhParametersPerJoint * joints.size());
  for (const DhJoint& j : joints) out.insert(out.end(), {j.a_m, j.alpha_rad, j.d_m, j.theta_offset_rad});
  return out;
}

Pose ForwardKinematics(const KinematicModel& model, const std::vector<double>& q) {
  CHECK_EQ(static_cast<int>(q.size()), model.num_joints()) << "one joint angle per joint";
  const std::vector<double> dh = model.DhParameters();
  double block[kPoseBlockSize];
  FlangeBlock(model, dh.data(), q.data(), block);
  return FromBlock(block);
}

}  // namespace cellcal
