// Held-out validation of a solution: K folds over the snapshots (leave-one-snapshot-out up to 50 snapshots),
// each fold solved again without its snapshots (RefitWithout: the same noise, from the solution), and every
// held-out point predicted from the rest: its pixel from the calibrated frames and the robot's reported
// flange pose, with the predicted covariance (the frames' joint covariance from the fold and the robot's and
// the pixel's noise, propagated through the projection). The calibration factor, the RMS over points of
// the standardized prediction errors (sqrt of the mean of e^T S^-1 e / 2), is 1 when the reported sigmas are
// honest; 1.5 means they are 1.5 times too small. Views of a static scene (a fixed camera seeing a static
// target) are not held out: every snapshot shows the same picture. Points whose chain needs a frame only the
// held-out snapshots determine (a board pose, an object seen in no other snapshot of its session) cannot be
// predicted and are counted apart.
#pragma once

#include <string>
#include <vector>

#include "solver/bundle_adjustment.h"

namespace cellcal {

struct CrossValidationOptions {
  int folds = 0;  // 0: one per snapshot up to kMaxDefaultFolds snapshots, else kMaxDefaultFolds
  int threads = 0;
};
constexpr int kMaxDefaultFolds = 50;

struct HeldOutSnapshot {
  int snapshot_id = 0;
  int fold = 0;
  long points = 0;                // predicted points
  double rms_px = 0;              // prediction error, per image axis
  double rms_mm = 0;              // the same at the target's distance (lateral), per axis
  double calibration_factor = 0;  // sqrt(mean e^T S^-1 e / 2) over its points
};

struct CrossValidationResult {
  int folds = 0;
  long points = 0;               // predicted
  long unpredictable = 0;        // held-out points no other snapshot can predict
  long static_scene_points = 0;  // not held out (static scenes)
  int failed_folds = 0;          // folds whose re-solve failed or whose covariance is not defined
  double calibration_factor = 0;
  double rms_px = 0, rms_mm = 0;
  // The mean over points of the negative log of the predicted density at the observed pixel (nats per point,
  // each point's two axes under its predicted 2x2 covariance, points taken one at a time): a proper score of
  // the prediction, lower is better. It rewards small errors and honest sigmas alike, so it can compare
  // models whose answers and sigmas both differ (solver/held_out_choice.h).
  double log_score = 0;
  std::vector<HeldOutSnapshot> snapshots;  // snapshot order
  bool applicable() const { return points > 0; }
};

// Throws InputError for bad options.
CrossValidationResult CrossValidate(const SolveResult& solution, const CrossValidationOptions& options);

}  // namespace cellcal
