// The pose prior rows and blocks (see pose_priors.h).
#include "solver/families/pose_priors.h"

#include <ceres/ceres.h>

#include "problems/residuals.h"

namespace cellcal {

BlockRows PriorRows(const Matrix6d& covariance, int rotation_group, int translation_group, int whole_group) {
  BlockRows rows;
  const bool diagonal = (covariance - Matrix6d(covariance.diagonal().asDiagonal())).isZero(0);
  for (int i = 0; i < 6; ++i) {
    if (!(covariance(i, i) > 0)) continue;
    rows.group.push_back(diagonal ? (i < 3 ? rotation_group : translation_group) : whole_group);
    rows.variance.push_back(diagonal ? covariance(i, i) : 1.0);
    rows.oblique.push_back(0.0);
  }
  return rows;
}

void AddPosePrior(
    BuildContext* ctx, FrameId frame, const Pose& measured, const Matrix6d& covariance, BlockRows rows) {
  const int block = ctx->values.PoseIndex(frame);
  if (ctx->Constant(block)) return;
  ctx->AddResidualBlock(PosePriorResidual::Create(measured, WhiteningOf(covariance)), nullptr, {block},
                        std::move(rows));
}

}  // namespace cellcal
