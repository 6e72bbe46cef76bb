// The robot pose prior family: the controller's reported flange pose of every snapshot is a measurement of
// that snapshot's flange frame with the robot's noise (its rotation and translation groups, or one factor on
// a full covariance). A robot declared exact holds its flange frames instead (constant blocks).
#include "solver/families/families.h"
#include "solver/families/pose_priors.h"

namespace cellcal {
namespace {

class RobotPosePrior : public ResidualFamily {
 public:
  const char* name() const override { return "robot pose prior"; }

  void RegisterNoiseGroups(const CellProblem& cp, const SolveOptions&, NoiseGroups* groups) const override {
    if (!cp.cell().robot.present) return;
    groups->Add(RobotRotationGroup());
    groups->Add(RobotTranslationGroup());
    groups->Add(RobotGroup());
  }

  void AddResiduals(BuildContext* ctx) const override {
    // Where the kinematics family registered its corrections, it measures the flange frames instead.
    if (!ctx->problem.cell().robot.present || ctx->values.Find(kKinematicsKind, 0)) return;
    const int rotation = *ctx->groups().Find(NoiseGroupKind::kRobotRotation),
              translation = *ctx->groups().Find(NoiseGroupKind::kRobotTranslation),
              whole = *ctx->groups().Find(NoiseGroupKind::kRobot);
    const Matrix6d& covariance = ctx->noise.robot_covariance;
    const BlockRows rows = PriorRows(covariance, rotation, translation, whole);
    for (int k = 0; k < ctx->problem.num_snapshots(); ++k) {
      const auto flange = ctx->problem.FlangeFrame(k);
      if (!flange) continue;
      AddPosePrior(ctx, *flange, *ctx->problem.frame(*flange).given, covariance, rows);
    }
  }
};

}  // namespace

std::shared_ptr<const ResidualFamily> RobotPosePriorFamily() { return std::make_shared<RobotPosePrior>(); }

}  // namespace cellcal
