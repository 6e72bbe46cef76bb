// Frame-by-frame comparison of two frame sets (a result against truth, or two results): translation error
// (mm) and rotation error (degrees) of every frame both hold.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "problems/cell.h"

namespace cellcal {

struct FrameError {
  std::string name;
  FrameKind kind = FrameKind::kCamera;
  double translation_error_mm = 0;  // |t_result - t_truth|, in the parent frame
  double rotation_error_deg = 0;    // angle of truth^-1 * result
  // Normalised estimation error squared, e^T Sigma^-1 e (6 dof), when the result frame carries a covariance.
  std::optional<double> nees;
};

// Frames present in both, in the order of `truth`.
std::vector<FrameError> CompareFrames(const FrameSet& truth, const FrameSet& result);

}  // namespace cellcal
