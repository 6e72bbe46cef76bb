// The views an intrinsics calibration keeps when it has more than it needs (a video's frames): chosen for
// coverage of the image and diversity of the target's pose, not every N-th. Greedy: the view with the most
// points first, then each time the view that adds the most of what the chosen ones lack, scored as the image
// cells (kCoverageCellsX x kCoverageCellsY) its corners reach that no chosen view reaches, plus how far its
// target pose lies from the nearest chosen one (the tilt of the target's plane, as its normal's direction in
// the camera, and its distance, from the homography of its points under a nominal camera). Frames of a
// video that repeat one pose then count once. docs/intrinsics.md.
#pragma once

#include <vector>

#include "problems/targets.h"
#include "solver/intrinsic_calibration.h"

namespace cellcal {

// Indices into `views` of at most `count` chosen views, in the order chosen (every view when there are no
// more than `count`). A view whose points give no homography (fewer than 4, or collinear) is chosen last.
std::vector<int> ChooseViews(const std::vector<CalibrationView>& views,
                             const TargetGeometry& target,
                             int width_px,
                             int height_px,
                             int count);

}  // namespace cellcal
