// The verdict on a solution, in words: good, use with caution, or not trustworthy, with every reason found
// and the advice that would fix it. The evidence: the noise estimated against the noise declared (a group
// off by more than 2x), the observations dropped (more than 10 % of the points or a whole snapshot makes
// the result suspect), the held-out calibration factor (above 1.5 the sigmas are too small), weak
// directions of the hand-eye transforms and fixed cameras and their cause in the robot's motion, and
// strongly correlated parameters of different frames.
#pragma once

#include <string>
#include <vector>

#include "solver/bundle_adjustment.h"
#include "solver/covariance.h"
#include "solver/cross_validation.h"
#include "solver/drop_influence.h"
#include "solver/held_out_choice.h"
#include "solver/model_check.h"
#include "solver/target_scale.h"

namespace cellcal {

enum class Rating { kGood, kUseWithCaution, kNotTrustworthy };
const char* RatingName(Rating rating);  // "good", "use with caution", "not trustworthy"

struct VerdictReason {
  Rating severity = Rating::kGood;  // kGood: a note that does not lower the rating
  std::string finding;              // what was seen, with the numbers
  std::string advice;               // what would fix it
};

struct Verdict {
  Rating rating = Rating::kGood;
  // The drop gate: more than 10 % of the points, or a whole snapshot, dropped as outliers.
  bool suspect = false;
  std::vector<VerdictReason> reasons;
};

// `covariance`, `cross_validation`, `drops`, `model_check`, `noise_choice` and `target_scale` may be null
// (not computed, not run).
Verdict AssessSolution(const SolveResult& solution,
                       const CovarianceReport* covariance,
                       const CrossValidationResult* cross_validation,
                       const DropInfluence* drops = nullptr,
                       const ModelCheck* model_check = nullptr,
                       const HeldOutCandidate* noise_choice = nullptr,
                       const TargetScale* target_scale = nullptr);

// The thresholds, written once (docs/solver.md).
constexpr double kNoiseRatioNoted = 2.0;          // estimated vs declared noise
constexpr double kDroppedFractionSuspect = 0.10;  // of the points
// A camera's residual RMS against its declared noise, over the best camera's: beyond it (and beyond
// kNoiseRatioNoted), not trustworthy.
constexpr double kCameraMisfitFactor = 5.0;
constexpr double kCalibrationFactorCaution = 1.5;
constexpr double kCalibrationFactorUntrustworthy = 3.0;
constexpr double kWeakDirectionRatio = 10.0;  // largest / smallest translation sigma of a frame
constexpr double kCorrelationNoted = 0.99;
constexpr double kShiftedViewsFactor =
    9.0;  // a camera's whole-view shifts of a moving board vs its noise, chi-square per dof

}  // namespace cellcal
