// The targets' declared size against the robot's translations. With a robot moving a camera or a target,
// metric scale enters twice: in the declared sizes of the printed targets and in the robot's reported
// translations. A print at 94 % of its declared size is absorbed by the camera poses as a depth error (the
// ViSP hand-eye 19 mm off in z with its square declared 25 mm instead of 23.6 mm) and leaves residuals that
// look like noise. The check profiles the cost over one common print scale s of every target (true size =
// s x declared): the cell re-solved, warm-started, with every target's lengths scaled by s on a few points
// around the minimum, the noise and the dropped points as solved; a parabola through them gives the scale
// the data prefer and its 1-sigma (where the cost rises by half a unit: chi-square 1). A scale more than
// kScaleRejectZ sigmas from 1 rejects the declared sizes, and the shift of every static frame between the
// declared and the preferred size is reported, like the model check's (docs/uncertainty.md §1.5).
#pragma once

#include <string>
#include <vector>

#include "problems/cell.h"
#include "solver/covariance.h"
#include "solver/model_check.h"
#include "solver/solve_result.h"

namespace cellcal {

struct TargetScaleOptions {
  int max_snapshots = 500;  // larger cells are not checked unless `always` (each point is a re-solve)
  bool always = false;
  double step = 0.01;  // the profile's spacing in s
  int threads = 0;
  // The profile linearised at the solution first (one normal-equation pass and two evaluations, no
  // re-solve); taken as the answer where its scale lies within linear_max_z of its sigmas from 1 (the
  // declared size fits, and a linearisation error cannot change that), else the re-solved profile decides.
  // 0: always the re-solved profile.
  double linear_max_z = 2.0;
  double linear_step = 1e-4;  // the central differences' step in s
};

struct TargetScale {
  bool run = false;
  std::string note;         // why not run, or why the scale is not determined
  bool determined = false;  // the cost has a minimum in s (a robot's translations or fixed offsets fix it)
  double scale = 1;         // true size over declared size, as the data prefer it
  double sigma = 0;         // its 1-sigma (with sigma0 above 1, scaled by it)
  double z = 0;             // (scale - 1) / sigma
  bool rejected = false;    // |z| > kScaleRejectZ
  int solves = 0;           // re-solves of the profile
  bool linearised = false;  // from the linearised profile (no re-solve: the declared size fits)
  // The result was solved with every target `scale` times its declared size (--estimate_target_scale):
  // the frames' covariance carries the scale's sigma.
  bool estimated = false;
  double solved_scale = 1;  // the scale every target was solved at (with `estimated`: the estimate)
  // Every static frame's shift from the declared size to `scale`, largest (in its sigma) first.
  std::vector<FrameShift> frames;
  // Per frame of the problem: its change per unit of scale ([rotation rad, translation m]), at `scale`.
  std::vector<Eigen::Matrix<double, 6, 1>> per_unit_scale;
  double max_sigmas() const { return frames.empty() ? 0.0 : frames.front().sigmas; }
};

constexpr double kScaleRejectZ = 3.29;  // 99.9 %, two-sided

// Every target's lengths (marker sides, squares, spacings, gaps, points) times `scale`.
Dataset WithTargetsScaled(Dataset dataset, double scale);

TargetScale CheckTargetScale(const SolveResult& result,
                             const CovarianceReport& covariance,
                             const TargetScaleOptions& options);

}  // namespace cellcal
