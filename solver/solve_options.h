// The options of a joint bundle adjustment: what is solved (the noise model, the robust loss, the outlier
// rejection, refined intrinsics, families of residuals beyond the built-in ones) and every threshold of the
// staged solve (docs/solver.md), each with its unit and the reason for its value. `Check()` says what is
// wrong with a set of options, in words, or returns empty.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace cellcal {

class ResidualFamily;

// The noise learned from the data (variance components, docs/solver.md §7).
struct VarianceOptions {
  int max_steps = 20;  // variance steps (each with a re-solve) before the estimates are taken as they are
  // Settled when no estimable group's variance moves by more than this fraction in one step, or by more than
  // `settle_sigmas` of the estimate's own sigma.
  double settle_relative = 0.01;
  double settle_sigmas = 0.1;
  // A group with less redundancy keeps its declared value (its estimate would be noise).
  double min_redundancy = 3.0;
  // ... except that a robot or CAD group with at least this much whose residuals are still significantly too
  // large is loosened, at most `max_loosening` in variance per step: a group declared far too precise has
  // almost no redundancy.
  double min_redundancy_to_loosen = 0.05;
  double max_loosening = 100.0;
  // Fisher scoring moves a factor down by at most this much in one step (a multiplier on the variance).
  double max_step_down = 0.25;
  // The Helmert matrix (the estimates' own covariance) costs a pass over the rows for every static column
  // squared: beyond this many free parameters the estimates' sigmas take its diagonal part.
  int max_helmert_parameters = 600;
  // The robot's noise is learned from above: its variance starts this many times the declared one.
  double robot_start_factor = 100.0;
  // Hold a group at its declared value as soon as its estimate, and where its last steps head, lie within one
  // of its sigmas of it (learn_noise.cc EarlyHolds), instead of once every group has settled.
  bool early_holds = true;
  // Between two steps the cell is re-solved by this many Levenberg-Marquardt iterations only (the noise moves
  // on, and the next step starts from there); once the steps settle, to convergence. 0: every re-solve to
  // convergence.
  int iterations_between_steps = 1;
  std::string Check() const;
};

// The robust start of a solve with outlier rejection (docs/solver.md §3).
struct RobustStartOptions {
  double cauchy_scale_sigmas = 2.0;  // the first solve's Cauchy loss, per point, in its camera's sigmas
  double tolerance = 1e-6;           // its function and parameter tolerance: it only finds which points fit
  // With the noise learned, the first solve holds the robot and CAD priors this many times looser in
  // variance, so the pixels show their own scatter rather than the robot's errors.
  double loose_prior_factor = 100.0;
  // A camera whose pixels scatter more than this (px), and more than `misplaced_ratio` times its declared
  // noise, at the robust solution is misplaced, not noisy: it is placed again from its views.
  double misplaced_px = 20.0;
  double misplaced_ratio = 10.0;
  // A declared camera noise the robust scale contradicts by more than this factor is restarted from it.
  double rescale_ratio = 2.0;
  // A camera placed again from its views this far from the first solution (degrees, metres) gets a second
  // robust solve from there.
  double second_opinion_deg = 5.0;
  double second_opinion_m = 0.1;
  std::string Check() const;
};

// A large cell's noise, first outlier set and model (view effects) learned on an evenly spread subset of its
// snapshots, then one finish over every observation (solver/subsample.h, docs/solver.md §7.1).
struct SubsampleOptions {
  bool enabled = true;
  // The subset keeps at least this many corners of every camera (all of a camera that has fewer), this many
  // snapshots, and this many views of every estimated frame (all of a frame seen less often).
  long min_corners_per_camera = 4000;
  int min_snapshots = 150;
  int min_views_per_frame = 4;
  // A subset of more than this fraction of the snapshots is not worth it: every snapshot is used.
  double max_fraction = 0.5;
  std::string Check() const;
};

struct SolveOptions {
  // The noise: estimated from the data (variance components, the declared values as the start), or as
  // declared.
  enum class Noise { kEstimate, kDeclared };
  Noise noise = Noise::kEstimate;
  // Before the solve, check the robot's pose conventions and the boards' layouts against the data
  // (conventions.h); a reading that fits far better than the declared one is an InputError naming the field.
  bool check_conventions = true;
  enum class Loss { kNone, kHuber, kCauchy };
  enum class LossScaleUnit { kPixels, kSigmas };  // the scale in pixels, or in each camera's pixel sigmas
  Loss loss = Loss::kNone;
  double loss_scale = 1.0;  // robust loss scale (applied per point), in loss_scale_unit
  LossScaleUnit loss_scale_unit = LossScaleUnit::kPixels;
  double outlier_sigma = 5.0;  // drop points whose whitened reprojection error exceeds this; 0 = keep all
  int max_rejection_rounds = 5;
  // A result that lost more than this fraction of its observations as outliers is not a calibration.
  double max_dropped_fraction = 0.3;
  // Refine every camera's intrinsics jointly, under the prior of its intrinsics_sigma (free without one).
  bool refine_intrinsics = false;
  // With refine_intrinsics: entries of the 18-value intrinsics block held at their value (0-3: fx, fy, cx,
  // cy; 4+i: distortion coefficient i), and fx / fy held at its initial ratio.
  std::vector<int> held_intrinsics;
  // With refine_intrinsics: the cameras refined (indices; empty: every camera). The others keep their
  // intrinsics as declared, except that one declared with an uncertainty is refined under it (which carries
  // that uncertainty into the answer, as the covariance of held intrinsics does).
  std::vector<int> refined_cameras;
  // With refine_intrinsics: the declared intrinsics' uncertainty as their prior (false: the data alone, as
  // the model check weighs them).
  bool intrinsics_prior = true;
  bool fix_aspect_ratio = false;
  int max_iterations = 200;
  int threads = 0;  // 0 = all cores
  // With `progress`, one line per solver iteration goes to `progress_line` (the library prints nothing).
  bool progress = false;
  std::function<void(const std::string& line)> progress_line;
  // The formulation of the problem: kFast, the solver's own (analytic Jacobians, one residual block per
  // target view with the robust loss per point inside it, the per-snapshot blocks eliminated by the Schur
  // complement); kReference, the plain one it is measured against (automatic differentiation, one residual
  // block per corner, Ceres' default solver options), for the benchmark.
  enum class Formulation { kFast, kReference };
  Formulation formulation = Formulation::kFast;
  double function_tolerance = 1e-12;
  double parameter_tolerance = 1e-12;
  double gradient_tolerance = 1e-14;
  // A direction of the normal equations whose eigenvalue (scaled to a unit diagonal) is below this fraction
  // of the largest is not determined by the data.
  double eigen_threshold = 1e-9;
  VarianceOptions variance;
  RobustStartOptions robust_start;
  SubsampleOptions subsample;
  // Errors shared by all corners of a view (a camera that saw a moving target at another moment, a rolling
  // shutter, a wrong intrinsic): kAuto models them, with the noise learned, for the cameras whose residual
  // structure shows them (residual_structure.h) as a per-view random effect, a perturbation of the target's
  // pose as the view sees it whose variance is learned as two more noise groups per camera; kOn models them
  // for every camera with such views; kOff never.
  enum class ViewEffect { kAuto, kOn, kOff };
  ViewEffect view_effect = ViewEffect::kAuto;
  // The cameras whose views carry the effect, with the 1-sigma its noise groups start from (rad, m): set by
  // the solve (kAuto, kOn); a caller may set them for a solve of its own.
  struct ViewEffectCamera {
    int camera = -1;
    double rotation_rad = 1e-3;
    double translation_m = 1e-3;
  };
  std::vector<ViewEffectCamera> view_effects;
  // The cameras' clock offsets (clock_offsets.h), from a board seen moving by several cameras: kAuto where
  // the snapshots carry times (snapshots.csv time_s), kOn also by the snapshot ids where they do not
  // (offsets in id steps), kOff never.
  enum class ClockOffsets { kAuto, kOn, kOff };
  ClockOffsets clock_offsets = ClockOffsets::kAuto;
  // With the clock offsets, each camera's rolling shutter too: a line time (s per image row), every point
  // of a view seen at its own row's time (kAuto), or every view at one time (kOff).
  enum class RollingShutter { kAuto, kOff };
  RollingShutter rolling_shutter = RollingShutter::kAuto;
  // The arm's kinematic model (cell.yaml robot.kinematics) with every snapshot's joint angles
  // (docs/kinematics.md): kAuto uses it where the cell declares it and every robot snapshot carries its
  // angles, each flange pose then predicted by the model with its DH corrections estimated in place of the
  // reported pose; kOn requires it (the solve is refused without); kOff keeps the reported poses.
  enum class Kinematics { kAuto, kOn, kOff };
  Kinematics kinematics = Kinematics::kAuto;
  // With the kinematics: kJoint estimates everything in one problem; kStaged solves the cell first from the
  // reported flange poses, then the DH corrections with every camera and target held at that first answer
  // (their uncertainty then does not reach the corrections' covariance; docs/kinematics.md §4.4).
  enum class KinematicsStages { kJoint, kStaged };
  KinematicsStages kinematics_stages = KinematicsStages::kJoint;
  // Families of residuals the problem holds beyond the built-in ones (reprojection, robot pose prior, marker
  // placement prior, intrinsics prior): each adds its unknowns, noise groups and residual blocks
  // (residual_family.h).
  std::vector<std::shared_ptr<const ResidualFamily>> families;

  // Empty when the options are consistent, else what is wrong.
  std::string Check() const;
};

}  // namespace cellcal
