// The joint bundle adjustment: one sparse Ceres problem over every observation of a dataset (MODEL.md).
// Parameter blocks for every unknown frame (camera extrinsics, hand-eye, target offsets, object poses per
// session, board poses and flange poses per snapshot); reprojection residuals, one block per target seen in
// one image; robot pose priors and CAD priors. Solved from the automatic initialisation, then observations
// beyond k sigma are dropped and the problem is solved again until nothing more is dropped.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "problems/cell.h"

namespace cellcal {

struct SolveOptions {
  enum class Loss { kNone, kHuber, kCauchy };
  Loss loss = Loss::kNone;
  double loss_scale_px = 1.0;  // robust loss scale in pixels (applied per point)
  double outlier_sigma = 5.0;  // drop points whose whitened reprojection error exceeds this; 0 = keep all
  int max_rejection_rounds = 5;
  // Refine every camera's intrinsics jointly, under the prior of its intrinsics_sigma (free without one).
  bool refine_intrinsics = false;
  // With refine_intrinsics: entries of the 18-value intrinsics block held at their value (0-3: fx, fy, cx,
  // cy; 4+i: distortion coefficient i), and fx / fy held at its initial ratio.
  std::vector<int> held_intrinsics;
  bool fix_aspect_ratio = false;
  int max_iterations = 200;
  int threads = 0;        // 0 = all cores
  bool progress = false;  // one line per iteration on stderr
  double function_tolerance = 1e-12;
  double parameter_tolerance = 1e-12;
  double gradient_tolerance = 1e-14;

  // Empty when the options are consistent, else what is wrong.
  std::string Check() const;
};

struct DroppedObservation {
  int snapshot_id = 0;
  std::string camera, target;
  int point = 0;
  double error_px = 0;  // reprojection error (norm) when dropped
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
  bool usable = false;
  std::string termination;                  // Ceres' termination message of the last solve
  double initial_cost = 0, final_cost = 0;  // Ceres cost 0.5 * sum of squared whitened residuals
  int iterations = 0;
  int rounds = 0;
  double seconds = 0;
  long num_residuals = 0, num_parameters = 0;  // parameters: free tangent-space dimensions (6 per free pose)
  // A-posteriori standard deviation of unit weight, sqrt(2 cost / (residuals - parameters)): 1 when the
  // declared noise is right (the statistically fair reading of reprojection RMS, which the estimated
  // parameters shrink).
  double sigma0 = 0;
  std::string linear_solver;
  FrameSet frames;  // every estimated frame (also the constant ones)
  std::map<std::string, ResidualStats> per_camera, per_target;
  std::map<int, ResidualStats> per_snapshot;
  ResidualStats overall;
  std::vector<RobotCorrection> robot_corrections;
  std::vector<DroppedObservation> dropped;
  std::vector<bool> dropped_mask;  // per observation of the dataset
  std::vector<std::string> initialization_log;
  std::map<std::string, CameraIntrinsics>
      intrinsics;  // per camera: refined (or as declared when not refined)
  bool intrinsics_refined = false;
};

// Throws UnsolvableError (gauge/solvability) and std::invalid_argument (options).
SolveResult SolveBundleAdjustment(const Dataset& dataset, const SolveOptions& options);

}  // namespace cellcal
