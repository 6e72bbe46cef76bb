// The rows of a pose prior (shared by the robot pose prior and the marker placement prior families).
#pragma once

#include "problems/cell.h"
#include "solver/residual_family.h"

namespace cellcal {

// Rows of a pose prior with this covariance over [rotation rad, translation m]: rotation and translation rows
// in their own groups when the covariance is diagonal, one group (a factor on the whole covariance)
// otherwise; exactly known components (variance 0) have no row.
BlockRows PriorRows(const Matrix6d& covariance, int rotation_group, int translation_group, int whole_group);

// Adds the prior `measured` with `covariance` on the pose block of `frame` (nothing for a constant frame).
void AddPosePrior(
    BuildContext* context, FrameId frame, const Pose& measured, const Matrix6d& covariance, BlockRows rows);

}  // namespace cellcal
