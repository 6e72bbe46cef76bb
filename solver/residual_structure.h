// The structure of the residuals that independent pixel noise cannot explain: per view of a moving target
// (a board, or a target on the flange, seen by at least two cameras in the same snapshot), the part of its
// whitened residuals that a small perturbation of the target's pose as that camera sees it would explain (a
// 6-dof fit: the target turned about its centroid and moved), tested per camera against the chi-square that
// independent noise allows, and the correlation of those fitted perturbations from one snapshot to the next.
// A camera that saw a moving target at another moment (no hardware trigger, a rolling shutter), or whose
// intrinsics are off, shows shifts shared by every corner of a view; counted as independent per corner they
// make the reported sigmas too small. The solve models them (SolveOptions::view_effect) from this test.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "problems/cell_problem.h"
#include "solver/noise.h"
#include "solver/parameter_table.h"

namespace cellcal {

// The views whose shared error can be told from the pose of what they see: views of a target on a
// per-snapshot mount (board, flange) that at least one other camera sees in the same snapshot, not a static
// scene, the camera not on the target's own mount.
std::vector<int> SharedErrorViews(const CellProblem& problem);

struct CameraResidualStructure {
  int camera = -1;
  int views = 0;             // views tested (at least 4 kept points each)
  double statistic = 0;      // sum over the views of the fitted part's whitened squared norm
  double dof = 0;            // 6 per view: what independent noise gives at most (the poses absorb some)
  double ratio = 0;          // statistic / dof
  double threshold = 0;      // the chi-square's 99.9 % quantile at dof
  double shared_rms_px = 0;  // RMS over the views' corners of the fitted shift (px)
  // The perturbations' spread, RMS per axis, less the share of the pixel noise in the fits.
  double rotation_rms_rad = 0, translation_rms_m = 0;
  // Correlation of the fitted perturbations (whitened) between consecutive snapshots: near 0 for errors
  // independent per view, near 1 for a slowly varying one (a clock offset with a smoothly moving target).
  // NaN with fewer than 5 consecutive pairs.
  double temporal_correlation = 0;
  int consecutive_pairs = 0;
  // Beyond chance (above the threshold) and large enough to matter (ratio above kSharedErrorRatio).
  bool significant = false;
  bool modelled = false;  // the solve modelled it as a per-view effect
  std::string Describe(const std::string& camera_name) const;
};

// A camera's shared error matters when its views' fitted part is this many times what noise gives: the
// views then carry 1 / ratio of the information independent noise would credit them with.
constexpr double kSharedErrorRatio = 1.2;

// Per camera with at least 5 tested views, under the solution's values (the whole model: model_residuals.h),
// intrinsics and noise (observations marked in `dropped` left out).
std::vector<CameraResidualStructure> MeasureResidualStructure(const CellProblem& problem,
                                                              const ParameterTable& values,
                                                              const std::vector<CameraIntrinsics>& intrinsics,
                                                              const NoiseModel& noise,
                                                              const std::vector<char>& dropped);

// Whether a camera's modelled view effects (SolveOptions::view_effects) are systematic rather than random:
// the shift of each view's centre by its effect, in the camera frame, regressed on where that centre is (a
// focal length off moves every view along its depth in proportion to the depth, a principal point off
// sideways); F is the regression's F statistic against a mean alone, over `views` views.
struct SystematicViewEffects {
  int camera = -1;
  int views = 0;
  double f_statistic = 0;
  double depth_slope = 0;   // d (depth shift) / d depth: about the focal length's relative error
  bool systematic = false;  // F beyond kSystematicF with at least 10 views
  std::string Describe(const std::string& camera_name) const;
};
constexpr double kSystematicF = 4.0;  // F(9, 3n - 12) exceeds 3.7 with probability 0.001 from n = 20 views

std::optional<SystematicViewEffects> TestViewEffects(const CellProblem& problem,
                                                     const ParameterTable& values,
                                                     int camera);

}  // namespace cellcal
