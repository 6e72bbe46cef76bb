// What a joint bundle adjustment returns: the problem and the options it was solved with (the covariance is
// computed against exactly these), the final value of every unknown, the noise it used and learned, and the
// same labelled for output: frames, residual statistics, robot corrections, dropped observations.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "problems/cell_problem.h"
#include "solver/noise.h"
#include "solver/parameter_table.h"
#include "solver/residual_structure.h"
#include "solver/solve_options.h"

namespace cellcal {

class NormalEquations;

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

// The subset of snapshots a large cell's noise, first outlier set and view effects were learned on
// (SolveOptions::subsample); the final solve, the outliers and the covariance are of every observation.
struct LearnedOn {
  int snapshots = 0, of_snapshots = 0;
  long observations = 0, of_observations = 0;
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
  // The normal equations at the answer, as the last observability check built them (no robust loss, the
  // answer's noise and kept points): SolveCell's covariance takes them (ComputeCovariance's `at_answer`)
  // instead of evaluating the same Jacobian again. Null where the solve used a robust loss.
  std::shared_ptr<NormalEquations> normal_equations;
  std::vector<Pose> poses;                   // per frame of the problem (the constant ones too)
  std::vector<CameraIntrinsics> intrinsics;  // per camera: refined, or as declared when not refined
  bool intrinsics_refined = false;
  std::vector<char> dropped;  // per observation of problem->observations()
  // The noise the final solve used (estimated, or as declared), and per noise group what was declared and
  // estimated, with the redundancy behind it.
  NoiseModel noise;
  std::vector<NoiseGroupEstimate> noise_estimates;
  int variance_iterations = 0;
  // Where the noise, the first outlier set and the view effects were learned on a subset of the snapshots:
  // its size.
  std::optional<LearnedOn> learned_on;
  // The errors shared within views, per camera with views of a moving target seen by other cameras too, as
  // measured before they were modelled (`modelled`: by a per-view effect, options.view_effects).
  std::vector<CameraResidualStructure> residual_structure;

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

}  // namespace cellcal
