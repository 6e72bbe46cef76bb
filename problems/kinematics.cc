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

std::string KinematicModel::ParameterName(int i) const {
  return joints[i / kDhParametersPerJoint].name + "." + kDhParameterNames[i % kDhParametersPerJoint];
}

std::string KinematicModel::ParameterLabel(int i) const {
  return ParameterName(i) + (IsDhLength(i % kDhParametersPerJoint) ? "_m" : "_rad");
}

std::map<std::string, double> KinematicModel::LabelledParameters() const {
  std::map<std::string, double> out;
  const std::vector<double> dh = DhParameters();
  for (size_t i = 0; i < dh.size(); ++i) out[ParameterLabel(static_cast<int>(i))] = dh[i];
  return out;
}

KinematicModel KinematicModel::WithParameters(const std::vector<double>& dh) const {
  CHECK_EQ(dh.size(), kDhParametersPerJoint * joints.size()) << "four parameters per joint";
  KinematicModel out = *this;
  for (int j = 0; j < num_joints(); ++j) {
    const double* p = dh.data() + kDhParametersPerJoint * j;
    out.joints[j].a_m = p[0], out.joints[j].alpha_rad = p[1], out.joints[j].d_m = p[2],
    out.joints[j].theta_offset_rad = p[3];
  }
  return out;
}

std::vector<Pose> JointOrigins(const KinematicModel& model) {
  auto rz = [](double a) {
    return Pose(Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ())), Eigen::Vector3d::Zero());
  };
  auto rx = [](double a) {
    return Pose(Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX())), Eigen::Vector3d::Zero());
  };
  auto shift = [](double x, double z) {
    return Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(x, 0, z));
  };
  std::vector<Pose> out;
  Pose carried = model.world_from_base;
  for (const DhJoint& j : model.joints) {
    const bool standard = model.convention == DhConvention::kStandard;
    const Pose before =
        standard ? rz(j.theta_offset_rad) : rx(j.alpha_rad) * shift(j.a_m, 0) * rz(j.theta_offset_rad);
    const Pose after = standard ? shift(0, j.d_m) * shift(j.a_m, 0) * rx(j.alpha_rad) : shift(0, j.d_m);
    out.push_back(carried * before);
    carried = after;
  }
  out.push_back(carried * model.last_from_flange);
  return out;
}

KinematicModel Ur5eModel() {
  KinematicModel m;
  const char* names[6] = {"shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3"};
  const double a[6] = {0, -0.425, -0.3922, 0, 0, 0};
  const double d[6] = {0.1625, 0, 0, 0.1333, 0.0997, 0.0996};
  const double alpha[6] = {kPi / 2, 0, 0, kPi / 2, -kPi / 2, 0};
  for (int i = 0; i < 6; ++i) {
    DhJoint j;
    j.name = names[i], j.a_m = a[i], j.alpha_rad = alpha[i], j.d_m = d[i];
    m.joints.push_back(j);
  }
  return m;
}

Pose ForwardKinematics(const KinematicModel& model, const std::vector<double>& q) {
  CHECK_EQ(static_cast<int>(q.size()), model.num_joints()) << "one joint angle per joint";
  const std::vector<double> dh = model.DhParameters();
  double block[kPoseBlockSize];
  FlangeBlock(model, dh.data(), q.data(), block);
  return FromBlock(block);
}

}  // namespace cellcal
