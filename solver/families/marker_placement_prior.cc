// The marker placement prior family: a target placed on its mount with a CAD offset and a tolerance has that
// offset as a measurement of its frame, within the tolerance scaled by the placement groups' factors.
#include "solver/families/families.h"
#include "solver/families/pose_priors.h"

namespace cellcal {
namespace {

class MarkerPlacementPrior : public ResidualFamily {
 public:
  const char* name() const override { return "marker placement prior"; }

  void RegisterNoiseGroups(const CellProblem& cp, const SolveOptions&, NoiseGroups* groups) const override {
    groups->Add(CadRotationGroup());
    groups->Add(CadTranslationGroup());
  }

  void AddResiduals(BuildContext* ctx) const override {
    const int rotation = *ctx->groups().Find(NoiseGroupKind::kCadRotation),
              translation = *ctx->groups().Find(NoiseGroupKind::kCadTranslation);
    for (int t = 0; t < ctx->problem.num_targets(); ++t) {
      const Target& target = ctx->problem.cell().targets[t];
      const auto frame = ctx->problem.TargetFrame(t);
      if (!frame || target.prior != OffsetPrior::kPrior) continue;
      const Matrix6d covariance = ctx->noise.CadCovariance(target);
      // CAD tolerances are always per axis.
      AddPosePrior(ctx, *frame, *ctx->problem.frame(*frame).given, covariance,
                   PriorRows(covariance, rotation, translation, translation));
    }
  }
};

}  // namespace

std::shared_ptr<const ResidualFamily> MarkerPlacementPriorFamily() {
  return std::make_shared<MarkerPlacementPrior>();
}

}  // namespace cellcal
