// The Monte Carlo proof of the covariance: N noisy replicas of a scenario, each solved from no initial guess,
// and per frame kind the mean NEES per degree of freedom (with its chi-square 95 % interval), the empirical
// RMS error against the predicted 1-sigma, and against the Cramer-Rao bound (the inverse Fisher information
// at the true parameters with the true noise).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "problems/parallel.h"
#include "problems/simulation/simulator.h"
#include "solver/baseline.h"
#include "solver/bundle_adjustment.h"

namespace cellcal {

struct MonteCarloOptions {
  std::string scenario = "paper_cell";
  int trials = 200;
  uint64_t seed = 1;  // trial i uses seed + i
  SimulationOverrides overrides;
  int threads = 0;  // trials run in parallel, one solver thread each (0 = all cores)
  // Called after each trial with the trials done and their number, one call at a time; may throw to stop.
  ProgressCallback progress;
  bool baseline = false;  // also run the averaging baseline on each replica
  BaselineOptions::Method baseline_method = BaselineOptions::Method::kPerMarker;
  // How a replica's observations are made: the simulated ones when empty, else this (e.g. rendered images and
  // detection, `--from_images`), given the simulation and the trial's seed.
  std::function<Dataset(const Simulation&, uint64_t)> observe;
  // The solve of every replica (noise estimated or declared); the covariance is scaled by the declared noise
  // when it is declared, by the estimated noise otherwise.
  SolveOptions::Noise noise = SolveOptions::Noise::kDeclared;
  // The noise every replica's cell declares, when it is not the simulated one (a user who declares a
  // datasheet value): every camera's pixel noise, the robot's translation and rotation noise.
  std::optional<double> declared_pixel_noise_px, declared_robot_noise_mm, declared_robot_noise_deg;
  // Every replica solved with --refine_intrinsics (the intrinsics then get a kind of their own,
  // "intrinsics": their NEES over the free entries against the true intrinsics; no RMSE columns).
  bool refine_intrinsics = false;
  // Fixed but uncertain intrinsics (overrides.intrinsics_sigma_px) carried into the covariance.
  bool consider_intrinsics = true;
  // Every replica solved as `cellcal solve` solves it (the model check, the weight of what was dropped and
  // the verdict), its rating counted; the kinds also over the replicas not rated "not trustworthy".
  bool verdicts = false;
  // With a kinematic model: the DH corrections with the rest of the cell (kJoint) or after it (kStaged).
  SolveOptions::KinematicsStages kinematics_stages = SolveOptions::KinematicsStages::kJoint;
};

// One noise group over the trials: what was declared, and the mean and spread of what was estimated.
struct NoiseStatistics {
  std::string unit;
  double declared = 0;
  long trials = 0, estimable = 0;             // trials with the group; of them, those with enough redundancy
  double mean_estimated = 0, rms_spread = 0;  // over the estimable trials
  double mean_redundancy = 0;
};

struct KindStatistics {
  long samples = 0;  // frames x trials
  double dof = 0;    // degrees of freedom of the NEES over all samples (6 per pose)
  double anees_per_dof = 0, anees_low = 0,
         anees_high = 0;  // mean NEES / 6 and the 95 % interval of that mean
  double rmse_translation_mm = 0, predicted_translation_mm = 0,
         crlb_translation_mm = 0;  // RMS of the error norm
  double rmse_rotation_deg = 0, predicted_rotation_deg = 0, crlb_rotation_deg = 0;
  double median_translation_mm = 0, median_rotation_deg = 0;
  // With the baseline: its errors on the same replicas (kind "object" is its fine, arm-camera pose; the
  // coarse global-camera pose is the kind "object_global").
  long baseline_samples = 0;
  double baseline_rmse_translation_mm = 0, baseline_rmse_rotation_deg = 0;
  double baseline_median_translation_mm = 0, baseline_median_rotation_deg = 0;
};

// One estimated kinematic parameter over the trials (kind "kinematics"), in mm or deg.
struct ParameterStatistics {
  std::string unit;
  long samples = 0;
  double rmse = 0, predicted = 0, crlb = 0;  // RMS error, RMS predicted sigma, RMS Cramer-Rao bound
};

// A calibrated arm at a tool point on held-out poses (Simulation::held_out_joint_angles): the RMS position
// error (mm) and the RMS orientation error (deg) of the declared model and of the calibrated one.
struct ToolPointStatistics {
  long samples = 0;  // poses x trials
  double before_mm = 0, after_mm = 0, before_deg = 0, after_deg = 0;
};

struct MonteCarloResult {
  std::string scenario;
  int trials = 0, failed = 0, baseline_failed = 0;
  double seconds = 0;
  std::map<std::string, KindStatistics> kinds;   // "camera", "hand_eye", "object", "target"
  std::map<std::string, NoiseStatistics> noise;  // by noise group name ("camera/arm pixels", ...)
  long observations = 0, dropped = 0;            // over the solved trials
  // With `verdicts`: the solved trials per rating ("good", "use with caution", "not trustworthy"), and the
  // kinds over the trials that were not rated "not trustworthy" (those a user would have used).
  std::map<std::string, int> verdicts;
  std::map<std::string, KindStatistics> kinds_trusted;
  // With a kinematic model (kinematic_arm): every estimated DH parameter (kind "kinematics" has their NEES,
  // lengths in its translation columns and angles in its rotation columns), and the tool point.
  std::map<std::string, ParameterStatistics> parameters;
  std::optional<ToolPointStatistics> tool_point;
};

// Throws InputError for a bad scenario or option.
MonteCarloResult RunMonteCarlo(const MonteCarloOptions& options);

}  // namespace cellcal
