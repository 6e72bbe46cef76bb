// The kinematic identifiability analysis (see kinematic_identifiability.h): numeric columns of the whitened
// flange pose error, a greedy Gram-Schmidt choice in the order of preference, least squares naming what a
// held parameter aliases, and the kept columns' information for the predicted sigmas and correlations.
#include "problems/kinematic_identifiability.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "problems/errors.h"

namespace cellcal {
namespace {

// Below this, a unit column's part outside the span of the ones before it is rounding: it adds no direction.
constexpr double kAliasTolerance = 1e-6;
constexpr double kCorrelationThreshold = 0.9;
constexpr double kStep = 1e-6;  // central differences (m, rad)

// The order parameters are taken in: every joint's theta offset, then d, a and alpha.
std::vector<int> PreferenceOrder(int joints) {
  std::vector<int> order;
  for (int p : {3, 2, 0, 1})
    for (int j = 0; j < joints; ++j) order.push_back(kDhParametersPerJoint * j + p);
  return order;
}

// The flange-frame error [rotation vector; translation] of `pose` against the nominal flange pose, whitened.
Vector6d Whitened(const Pose& nominal, const Pose& pose, double sr, double st) {
  Vector6d e = LogPose(nominal.Inverse() * pose);
  e.head<3>() /= sr;
  e.tail<3>() /= st;
  return e;
}

// Columns: the base's six (world perturbation of the whole flange pose), the tool's six, then every DH
// parameter; 6 rows per snapshot.
Eigen::MatrixXd Columns(const KinematicModel& model,
                        const std::vector<std::vector<double>>& q,
                        double sr,
                        double st) {
  const std::vector<double> dh = model.DhParameters();
  const int n = static_cast<int>(dh.size());
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6 * q.size(), 12 + n);
  for (size_t k = 0; k < q.size(); ++k) {
    const Pose nominal = ForwardKinematics(model, q[k]);
    auto rows = J.middleRows(6 * k, 6);
    for (int c = 0; c < 6; ++c) {
      Vector6d d = Vector6d::Zero();
      d[c] = kStep;
      rows.col(c) = (Whitened(nominal, ExpPose(d) * nominal, sr, st) -
                     Whitened(nominal, ExpPose(-d) * nominal, sr, st)) /
                    (2 * kStep);
      rows.col(6 + c) = (Whitened(nominal, nominal * ExpPose(d), sr, st) -
                         Whitened(nominal, nominal * ExpPose(-d), sr, st)) /
                        (2 * kStep);
    }
    for (int i = 0; i < n; ++i) {
      std::vector<double> plus = dh, minus = dh;
      plus[i] += kStep, minus[i] -= kStep;
      rows.col(12 + i) = (Whitened(nominal, ForwardKinematics(model.WithParameters(plus), q[k]), sr, st) -
                          Whitened(nominal, ForwardKinematics(model.WithParameters(minus), q[k]), sr, st)) /
                         (2 * kStep);
    }
  }
  return J;
}

// What a column of the span stands for, in words.
std::string SpanName(const KinematicModel& model, int column) {
  if (column < 6) return "the world frame (the robot base)";
  if (column < 12) return "the flange mounts (hand-eye, flange targets)";
  return model.ParameterName(column - 12);
}

// The names of the accepted columns a held column is a combination of (coefficients above 5 % of the
// largest), each mount named once.
std::string AliasNames(const KinematicModel& model,
                       const Eigen::MatrixXd& accepted_unit,
                       const std::vector<int>& accepted,
                       const Eigen::VectorXd& column_unit) {
  if (accepted.empty()) return "nothing: it has no effect on the flange pose";
  const Eigen::VectorXd x = accepted_unit.colPivHouseholderQr().solve(column_unit);
  const double largest = x.cwiseAbs().maxCoeff();
  std::vector<std::string> names;
  for (size_t i = 0; i < accepted.size(); ++i) {
    if (std::abs(x[i]) < 0.05 * largest) continue;
    const std::string name = SpanName(model, accepted[i]);
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  }
  std::ostringstream o;
  for (size_t i = 0; i < names.size(); ++i)
    o << (i ? (i + 1 == names.size() ? " and " : ", ") : "") << names[i];
  return o.str();
}

}  // namespace

int KinematicIdentifiability::NumEstimated() const {
  return static_cast<int>(std::count_if(parameters.begin(), parameters.end(),
                                        [](const KinematicParameter& p) { return p.estimated; }));
}

namespace {

// Greedy choice of the columns of J: the absorbed directions first, then the requested parameters in order
// of preference; a parameter that adds no direction is held (or kept for its prior), what it aliases named.
// Returns the accepted columns.
std::vector<int> ChooseColumns(const KinematicModel& model,
                               const Eigen::MatrixXd& J,
                               KinematicIdentifiability* out) {
  std::vector<int> candidates;
  for (int c = 0; c < 6; ++c)
    if (out->world_absorbs) candidates.push_back(c);
  for (int c = 6; c < 12; ++c)
    if (out->mounts_absorb) candidates.push_back(c);
  for (int i : PreferenceOrder(model.num_joints()))
    if (out->parameters[i].requested) candidates.push_back(12 + i);
  std::vector<int> accepted;
  Eigen::MatrixXd basis(J.rows(), 0), accepted_unit(J.rows(), 0);
  for (int c : candidates) {
    const double norm = J.col(c).norm();
    Eigen::VectorXd unit = norm > 0 ? Eigen::VectorXd(J.col(c) / norm) : Eigen::VectorXd(J.col(c));
    Eigen::VectorXd r = unit;
    for (int pass = 0; pass < 2; ++pass) r -= basis * (basis.transpose() * r);
    if (norm > 0 && r.norm() > kAliasTolerance) {
      basis.conservativeResize(Eigen::NoChange, basis.cols() + 1);
      basis.col(basis.cols() - 1) = r / r.norm();
      accepted_unit.conservativeResize(Eigen::NoChange, accepted_unit.cols() + 1);
      accepted_unit.col(accepted_unit.cols() - 1) = unit;
      accepted.push_back(c);
      if (c >= 12) out->parameters[c - 12].estimated = true, ++out->rank;
      continue;
    }
    if (c < 12) continue;
    KinematicParameter& p = out->parameters[c - 12];
    p.aliases = AliasNames(model, accepted_unit, accepted, unit);
    p.estimated = p.has_prior;
    out->findings.push_back(p.name + " aliases " + p.aliases +
                            (p.has_prior ? ": estimated through its prior alone"
                                         : ": only their combination is seen; held at its nominal value"));
  }
  return accepted;
}

// The accepted columns' information: each kept parameter's predicted sigma, and its correlations above the
// threshold with the other kept parameters and with the mounts (the largest over a mount's six directions).
void AddCorrelations(const KinematicModel& model,
                     const Eigen::MatrixXd& J,
                     const std::vector<int>& accepted,
                     KinematicIdentifiability* out) {
  Eigen::MatrixXd A(J.rows(), accepted.size());
  for (size_t i = 0; i < accepted.size(); ++i) A.col(i) = J.col(accepted[i]);
  const Eigen::MatrixXd covariance =
      (A.transpose() * A).ldlt().solve(Eigen::MatrixXd::Identity(accepted.size(), accepted.size()));
  for (size_t i = 0; i < accepted.size(); ++i) {
    if (accepted[i] < 12) continue;
    KinematicParameter& p = out->parameters[accepted[i] - 12];
    p.predicted_sigma = std::sqrt(covariance(i, i));
    for (size_t k = 0; k < accepted.size(); ++k) {
      if (k == i || (accepted[k] >= 12 && k < i)) continue;
      const double rho = covariance(i, k) / std::sqrt(covariance(i, i) * covariance(k, k));
      if (std::abs(rho) <= kCorrelationThreshold) continue;
      const std::string other = SpanName(model, accepted[k]);
      auto same = std::find_if(out->correlations.begin(), out->correlations.end(),
                               [&](const auto& c) { return c.first == p.name && c.second == other; });
      if (same == out->correlations.end())
        out->correlations.push_back({p.name, other, rho});
      else if (std::abs(rho) > std::abs(same->value))
        same->value = rho;
    }
  }
  for (const KinematicCorrelation& c : out->correlations) {
    std::ostringstream o;
    o << c.first << " and " << c.second << " are correlated (" << std::fixed << std::setprecision(3)
      << c.value << "): the poses hardly tell them apart";
    out->findings.push_back(o.str());
  }
}

}  // namespace

KinematicIdentifiability AnalyseKinematics(const KinematicModel& model,
                                           const std::vector<std::vector<double>>& q,
                                           bool world_absorbs,
                                           bool mounts_absorb,
                                           double sigma_rotation_rad,
                                           double sigma_translation_m) {
  KinematicIdentifiability out;
  out.world_absorbs = world_absorbs;
  out.mounts_absorb = mounts_absorb;
  for (int i = 0; i < kDhParametersPerJoint * model.num_joints(); ++i) {
    const DhJoint& j = model.joints[i / kDhParametersPerJoint];
    KinematicParameter p;
    p.name = model.ParameterName(i);
    p.requested = !j.estimate || (*j.estimate)[i % kDhParametersPerJoint];
    p.has_prior = j.prior_sigma[i % kDhParametersPerJoint] > 0;
    out.parameters.push_back(p);
  }
  if (q.empty()) return out;
  const Eigen::MatrixXd J = Columns(model, q, sigma_rotation_rad > 0 ? sigma_rotation_rad : 1.0,
                                    sigma_translation_m > 0 ? sigma_translation_m : 1.0);
  AddCorrelations(model, J, ChooseColumns(model, J, &out), &out);
  return out;
}

std::string KinematicAgreement::Describe() const {
  std::ostringstream o;
  o << "the declared kinematics puts the flange " << std::fixed << std::setprecision(1)
    << median_translation_m * 1e3 << " mm / " << std::setprecision(2) << median_rotation_rad * 180 / kPi
    << " deg (median over " << snapshots << " snapshots) from the flange poses the controller reported";
  return o.str();
}

KinematicAgreement CompareWithReportedPoses(const CellProblem& problem) {
  KinematicAgreement out;
  const auto& model = problem.cell().robot.kinematics;
  if (!model) return out;
  std::vector<double> t, r;
  for (const Snapshot& s : problem.dataset().snapshots) {
    if (s.joint_angles_rad.empty() || !s.measured_world_from_flange) continue;
    const Pose d = s.measured_world_from_flange->Inverse() * ForwardKinematics(*model, s.joint_angles_rad);
    t.push_back(d.translation.norm());
    r.push_back(RotationAngle(d.rotation));
  }
  out.snapshots = static_cast<int>(t.size());
  if (t.empty()) return out;
  std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
  std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
  out.median_translation_m = t[t.size() / 2];
  out.median_rotation_rad = r[r.size() / 2];
  return out;
}

void CheckKinematicsAgainstReportedPoses(const CellProblem& problem) {
  const KinematicAgreement agreement = CompareWithReportedPoses(problem);
  if (agreement.Refused())
    throw InputError("cell.yaml: robot.kinematics: " + agreement.Describe() +
                     ": the model, its convention (dh or modified_dh), the joint order or joint_unit is not "
                     "the robot's (a controller reports its own model's poses); fix it, or solve with "
                     "--kinematics=off");
}

std::optional<KinematicIdentifiability> AnalyseKinematics(const CellProblem& problem) {
  const Robot& robot = problem.cell().robot;
  if (!robot.kinematics) return std::nullopt;
  std::vector<std::vector<double>> q;
  for (int k = 0; k < problem.num_snapshots(); ++k)
    if (problem.FlangeFrame(k) && !problem.dataset().snapshots[k].joint_angles_rad.empty())
      q.push_back(problem.dataset().snapshots[k].joint_angles_rad);
  if (q.empty()) return std::nullopt;
  bool world_anchored = false, mount_free = false;
  for (const FrameInfo& f : problem.frames()) {
    if (f.parent.kind == MountKind::kWorld && f.constant) world_anchored = true;
    if (f.parent.kind == MountKind::kFlange && !f.constant) mount_free = true;
  }
  return AnalyseKinematics(*robot.kinematics, q, !world_anchored, mount_free, robot.noise_rotation_rad,
                           robot.noise_translation_m);
}

}  // namespace cellcal
