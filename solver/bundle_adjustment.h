// The joint bundle adjustment: one sparse Ceres problem over every observation of a cell (MODEL.md).
// Parameter blocks for every unknown frame of the CellProblem (camera extrinsics, hand-eye, target offsets,
// object poses per session, board and flange poses per snapshot); reprojection residuals, one block per
// target view; robot pose priors and CAD priors. Solved from the automatic initialisation (or a given start),
// then observations beyond k sigma are dropped and the problem is solved again until nothing more is dropped.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "problems/cell_problem.h"
#include "solver/noise.h"
#include "solver/parameter_table.h"
#include "solver/solve_options.h"

namespace cellcal {

struct DroppedObservation {
  int snapshot_id = 0;
  std::string camera, target;
  int point = 0;
  double error_px = 0;  // reprojection error (norm) when dropped; -1 behind the camera
};

struct ResidualStats {
  long points = 0;
  double rms_px = 0;  // per image axis
};

struct RobotCorrection {
  int snapshot_id = 0;
  double translation_mm = 0, rotation_deg = 0;  // estimated vs reported flange pose
};

struct SolveResult {
  // What was solved and how: the covariance is computed against exactly this problem and these options.
  std::shared_ptr<const CellProblem> problem;
  SolveOptions options;

  bool usable = false;
  std::string termination;                  // Ceres' termination message of the last solve
  double initial_cost = 0, final_cost = 0;  // Ceres cost 0.5 * sum of squared whitened residuals
  int iterations = 0;
  int rounds = 0;
  double seconds = 0;
  // Where the time went (wall seconds), in order: "initialization", "observability", every solve round
  // ("round N build" and "round N solve"), "variance components", "outliers", "statistics".
  std::vector<std::pair<std::string, double>> phase_seconds;
  long num_residuals = 0, num_parameters = 0;  // parameters: free tangent-space dimensions (6 per free pose)
  // A-posteriori standard deviation of unit weight, sqrt(2 cost / (residuals - parameters)): 1 when the
  // declared noise is right (the statistically fair reading of reprojection RMS, which the estimated
  // parameters shrink).
  double sigma0 = 0;
  std::string linear_solver;

  // Every unknown of the solve at its final value (the frames' poses, refined intrinsics, the families' own).
  ParameterTable parameters;
  std::vector<Pose> poses;                   // per frame of the problem (the constant ones too)
  std::vector<CameraIntrinsics> intrinsics;  // per camera: refined, or as declared when not refined
  bool intrinsics_refined = false;
  std::vector<char> dropped;  // per observation of problem->observations()
  // The noise the final solve used (estimated, or as declared), and per noise group what was declared and
  // estimated, with the redundancy behind it.
  NoiseModel noise;
  std::vector<NoiseGroupEstimate> noise_estimates;
  int variance_iterations = 0;

  // The same, labelled for output.
  FrameSet frames;
  std::map<std::string, ResidualStats> per_camera, per_target;
  std::map<int, ResidualStats> per_snapshot;
  ResidualStats overall;
  std::vector<RobotCorrection> robot_corrections;
  std::vector<DroppedObservation> dropped_observations;
  std::vector<std::pair<int, std::string>>
      dropped_images;                  // (snapshot id, camera): every point of the image dropped
  std::vector<int> dropped_snapshots;  // snapshot ids: every point of the snapshot dropped
  double dropped_fraction = 0;         // of all observations
  std::vector<std::string> initialization_log;
};

// Solves from the automatic initialisation, or from `start` (a pose per frame of the problem) when given.
// Throws UnsolvableError (gauge, solvability) and InputError (options).
SolveResult SolveBundleAdjustment(std::shared_ptr<const CellProblem> problem,
                                  const SolveOptions& options,
                                  const std::vector<Pose>* start = nullptr);
// The same for a dataset, indexed first.
SolveResult SolveBundleAdjustment(const Dataset& dataset, const SolveOptions& options);

// What the rest of the data say without some of it: `result`'s problem solved again from its values under
// its noise (neither re-estimated nor re-weighted, no outlier rounds), with `dropped` (per observation; its
// own dropped ones included) left out. For cross-validation.
SolveResult RefitWithout(const SolveResult& result, const std::vector<char>& dropped);

}  // namespace cellcal
