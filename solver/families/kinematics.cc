// The kinematics family (SolveOptions::kinematics, docs/kinematics.md): every robot snapshot's flange frame
// is measured by the arm's forward kinematics of its joint angles, through the declared DH parameters plus
// corrections that are unknowns of the solve, with the robot's noise (its rotation and translation groups,
// learned like the reported poses' noise). It replaces the robot pose prior of those snapshots. The
// corrections form one block shared by every snapshot; the parameters the identifiability analysis holds
// (kinematic_identifiability.h) or cell.yaml leaves out stay at their nominal value, and a declared prior
// sigma adds a row per corrected parameter.
#include <ceres/dynamic_autodiff_cost_function.h>
#include <ceres/manifold.h>

#include "problems/errors.h"
#include "problems/kinematic_identifiability.h"
#include "solver/families/families.h"
#include "solver/families/pose_priors.h"

namespace cellcal {
namespace {

// r = W [rotation vector; translation] of FK(q; nominal + delta)^-1 * world_from_flange, the error in the
// flange frame as the robot pose prior has it. Blocks: the flange pose (7), the DH corrections (4 per joint).
class KinematicFlangeResidual {
 public:
  KinematicFlangeResidual(KinematicModel model, std::vector<double> q, PoseWhitening whitening)
      : model_(std::move(model)),
        q_(std::move(q)),
        nominal_(model_.DhParameters()),
        whitening_(std::move(whitening)) {}

  template <typename T>
  bool operator()(T const* const* blocks, T* r) const {
    const T* flange = blocks[0];
    const T* delta = blocks[1];
    std::vector<T> dh(nominal_.size()), q(q_.size());
    for (size_t i = 0; i < nominal_.size(); ++i) dh[i] = T(nominal_[i]) + delta[i];
    for (size_t i = 0; i < q_.size(); ++i) q[i] = T(q_[i]);
    T fk[kPoseBlockSize], inverse[kPoseBlockSize], error[kPoseBlockSize];
    FlangeBlock(model_, dh.data(), q.data(), fk);
    InvertPose(fk, inverse);
    ComposePoses(inverse, flange, error);
    WhitenPoseError(whitening_, error, r);
    return true;
  }

  static ceres::CostFunction* Create(const KinematicModel& model,
                                     const std::vector<double>& q,
                                     PoseWhitening whitening) {
    const int rows = static_cast<int>(whitening.rows());
    auto* cost = new ceres::DynamicAutoDiffCostFunction<KinematicFlangeResidual, 8>(
        new KinematicFlangeResidual(model, q, std::move(whitening)));
    cost->AddParameterBlock(kPoseBlockSize);
    cost->AddParameterBlock(kDhParametersPerJoint * model.num_joints());
    cost->SetNumResiduals(rows);
    return cost;
  }

 private:
  KinematicModel model_;
  std::vector<double> q_, nominal_;
  PoseWhitening whitening_;
};

// r_i = delta_i / sigma_i for every corrected parameter with a declared prior sigma.
class CorrectionPrior {
 public:
  CorrectionPrior(std::vector<int> index, std::vector<double> sigma)
      : index_(std::move(index)), sigma_(std::move(sigma)) {}
  template <typename T>
  bool operator()(T const* const* blocks, T* r) const {
    for (size_t k = 0; k < index_.size(); ++k) r[k] = blocks[0][index_[k]] / T(sigma_[k]);
    return true;
  }

 private:
  std::vector<int> index_;
  std::vector<double> sigma_;
};

class Kinematics : public ResidualFamily {
 public:
  const char* name() const override { return "kinematics"; }

  void RegisterUnknowns(const CellProblem& cp,
                        const SolveOptions& opt,
                        const std::vector<CameraIntrinsics>&,
                        ParameterTable* table) const override {
    if (!UsesKinematics(cp, opt)) return;
    const KinematicModel& model = *cp.cell().robot.kinematics;
    const KinematicIdentifiability id = *AnalyseKinematics(cp);
    const int n = kDhParametersPerJoint * model.num_joints();
    ParameterBlock b;
    b.kind = kKinematicsKind;
    b.owner = 0;
    b.label = "kinematics";
    b.ambient = n;
    std::vector<int> held;
    for (int i = 0; i < n; ++i) {
      if (!id.parameters[i].estimated) held.push_back(i);
      b.row_names.push_back(model.ParameterLabel(i));
    }
    if (static_cast<int>(held.size()) == n) {
      b.constant = true;
    } else if (!held.empty()) {
      b.new_manifold = [n, held] { return new ceres::SubsetManifold(n, held); };
    }
    table->Add(std::move(b), std::vector<double>(n, 0.0));
  }

  void AddResiduals(BuildContext* ctx) const override {
    const CellProblem& cp = ctx->problem;
    const auto block = ctx->values.Find(kKinematicsKind, 0);
    if (!block) return;
    const KinematicModel& model = *cp.cell().robot.kinematics;
    const int rotation = *ctx->groups().Find(NoiseGroupKind::kRobotRotation),
              translation = *ctx->groups().Find(NoiseGroupKind::kRobotTranslation),
              whole = *ctx->groups().Find(NoiseGroupKind::kRobot);
    const Matrix6d& covariance = ctx->noise.robot_covariance;
    const BlockRows rows = PriorRows(covariance, rotation, translation, whole);
    for (int k = 0; k < cp.num_snapshots(); ++k) {
      const auto flange = cp.FlangeFrame(k);
      if (!flange) continue;
      const int pose = ctx->values.PoseIndex(*flange);
      if (ctx->Constant(pose) && ctx->Constant(*block)) continue;
      ctx->AddResidualBlock(KinematicFlangeResidual::Create(model, cp.dataset().snapshots[k].joint_angles_rad,
                                                            WhiteningOf(covariance)),
                            nullptr, {pose, *block}, rows);
    }
    AddCorrectionPrior(ctx, model, *block);
  }

 private:
  static void AddCorrectionPrior(BuildContext* ctx, const KinematicModel& model, int block) {
    if (ctx->Constant(block)) return;
    // A requested parameter with a prior is always estimated (kinematic_identifiability.h).
    std::vector<int> index;
    std::vector<double> sigma;
    for (int i = 0; i < kDhParametersPerJoint * model.num_joints(); ++i) {
      const DhJoint& j = model.joints[i / kDhParametersPerJoint];
      const int p = i % kDhParametersPerJoint;
      if (j.prior_sigma[p] > 0 && (!j.estimate || (*j.estimate)[p]))
        index.push_back(i), sigma.push_back(j.prior_sigma[p]);
    }
    if (index.empty()) return;
    const int n = static_cast<int>(index.size());
    auto* cost =
        new ceres::DynamicAutoDiffCostFunction<CorrectionPrior, 8>(new CorrectionPrior(index, sigma));
    cost->AddParameterBlock(kDhParametersPerJoint * model.num_joints());
    cost->SetNumResiduals(n);
    ctx->AddResidualBlock(cost, nullptr, {block}, BlockRows::Uniform(n, -1, 1.0));
  }
};

}  // namespace

std::string KinematicsNotUsedReason(const CellProblem& cp) {
  const Robot& robot = cp.cell().robot;
  if (!robot.present || !robot.kinematics) return "the cell declares no robot.kinematics";
  if (robot.IsExact()) return "the robot is declared exact (its flange poses are held)";
  // An exact component would hold the flange at the reported pose, which the model replaces.
  if (robot.NoiseCovariance().diagonal().minCoeff() <= 0)
    return "robot.noise declares a component exact (0), which holds it at the reported flange pose";
  for (int k = 0; k < cp.num_snapshots(); ++k)
    if (cp.FlangeFrame(k) && cp.dataset().snapshots[k].joint_angles_rad.empty())
      return "snapshot " + std::to_string(cp.dataset().snapshots[k].id) +
             " has no joint angles (snapshots.csv's q_ columns)";
  return "";
}

bool UsesKinematics(const CellProblem& cp, const SolveOptions& opt) {
  if (opt.kinematics == SolveOptions::Kinematics::kOff) return false;
  const std::string missing = KinematicsNotUsedReason(cp);
  if (missing.empty()) {
    CheckKinematicsAgainstReportedPoses(cp);
    return true;
  }
  if (opt.kinematics == SolveOptions::Kinematics::kOn)
    throw InputError("--kinematics=on: the kinematic model cannot be used: " + missing +
                     " (docs/kinematics.md §4)");
  return false;
}

std::optional<KinematicModel> CalibratedKinematics(const CellProblem& cp, const ParameterTable& values) {
  const auto block = values.Find(kKinematicsKind, 0);
  if (!block || !cp.cell().robot.kinematics) return std::nullopt;
  const KinematicModel& nominal = *cp.cell().robot.kinematics;
  std::vector<double> dh = nominal.DhParameters();
  for (size_t i = 0; i < dh.size(); ++i) dh[i] += values.data(*block)[i];
  return nominal.WithParameters(dh);
}

std::shared_ptr<const ResidualFamily> KinematicsFamily() { return std::make_shared<Kinematics>(); }

}  // namespace cellcal
