// Uncertainty of a solution: the covariance of every estimated block, computed by accumulating J^T J block by
// block and eliminating the per-snapshot blocks (flange and board poses) by their Schur complement, so that
// it scales to a million observations; observability from the eigenvalues of that complement; propagation to
// points users act on; and the consistency figures (NEES) that Monte Carlo checks.
//
// Convention (docs/uncertainty.md): a pose's covariance is 6x6 over [rotation (rad), translation (m)], both
// in the PARENT frame: pose' = (Exp(theta) * R, t + dt). Ceres' quaternion tangent is half the rotation
// vector; it is converted here, so the rotation block is in radians. An intrinsics block's covariance is over
// its 18 entries [fx, fy, cx, cy, 14 distortion coefficients], zero where an entry is held.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "problems/cell_problem.h"
#include "solver/bundle_adjustment.h"
#include "solver/observability.h"

namespace cellcal {

struct BlockCovariance {
  FrameId frame;
  std::string name;  // the frame's label
  FrameKind kind = FrameKind::kCamera;
  bool per_snapshot = false;
  Matrix6d covariance = Matrix6d::Zero();  // [rotation rad, translation m], parent frame
  // The part of `covariance` that comes from the uncertainty of intrinsics held fixed (zero when none).
  Matrix6d from_intrinsics = Matrix6d::Zero();
  // Fraction of the translation and of the rotation variance (traces) that comes from the intrinsics.
  double intrinsics_share_translation() const;
  double intrinsics_share_rotation() const;
  Eigen::Vector3d sigma_rotation_deg() const;
  Eigen::Vector3d sigma_translation_mm() const;
};

struct StrongCorrelation {
  std::string a, b;  // "camera/arm.tz", "intrinsics/cam_0.fx"
  double rho = 0;
};

// A 3-D point and its covariance, for what users act on.
struct PointUncertainty {
  std::string name;            // "object/box@session_0:origin", "target/box_m0@session_0:point 2", ...
  Eigen::Vector3d position_m;  // in world (the robot base)
  Eigen::Matrix3d covariance;  // m^2
  Eigen::Vector3d sigma_mm() const;
  Eigen::Vector3d ellipsoid95_semi_axes_mm() const;  // sorted descending
};

struct CovarianceOptions {
  bool noise_known = false;  // scale by the declared noise (variance factor 1), not by s0^2
  // Relative eigenvalue (after scaling to unit diagonal) below which a direction is unobservable.
  double eigen_threshold = 1e-9;
  bool per_snapshot = true;  // also report flange and board covariances
  // Intrinsics held fixed (no --refine_intrinsics) but uncertain (IntrinsicsCovariance): their covariance
  // carried into the static blocks, C = A^-1 (s0^2) + G C_k G^T with G = A^-1 B the sensitivity of the
  // estimate to the fixed intrinsics ("consider" covariance). Per-snapshot blocks do not get it.
  bool consider_intrinsics = true;
  // A noise group's variance learned from the data (its estimate used, not the declared value) is itself
  // uncertain: with nu degrees of freedom the true variance is on average nu / (nu - 2) times the estimate.
  // The part of the covariance that comes from each such group (d Sigma / d log variance, by finite
  // difference) is widened by that factor (at most kMaxLearnedNoiseFactor), so that an estimate learned from
  // few residuals (a handful of markers' CAD placement, a few robot poses) is not used as if known.
  bool learned_noise_uncertainty = true;
};

constexpr double kMaxLearnedNoiseFactor = 3.0;

// One learned noise group whose own uncertainty widened the covariance.
struct LearnedNoiseWidening {
  std::string group;  // the noise group's name
  double dof = 0;     // the estimate's degrees of freedom
  double factor = 1;  // on that group's part of the covariance: nu / (nu - 2), capped
};

using Matrix18d = Eigen::Matrix<double, 18, 18>;

// The covariance of one static unknown of the parameter table, over its reported rows (a pose: [rotation rad,
// translation m] in the parent frame; intrinsics: the 18 entries; a family's kind: its own rows).
struct ParameterCovariance {
  std::string kind;  // the parameter table's kind and owner
  int owner = -1;
  std::string label;
  std::vector<std::string> row_names;
  int offset = 0;  // its first row in the joint static covariance
  Eigen::MatrixXd covariance;
};

struct CovarianceReport {
  bool observable = false;
  double variance_factor = 1.0;           // s0^2 applied (1 with noise_known)
  std::vector<std::string> unobservable;  // what is not determined, and why, in words
  bool intrinsics_considered = false;     // the fixed intrinsics' covariance is in the static blocks
  std::vector<BlockCovariance> blocks;    // static blocks first, then per-snapshot ones
  std::vector<StrongCorrelation> strong;  // |rho| > 0.95 between parameters of different blocks
  std::vector<LearnedNoiseWidening> learned_noise;  // the groups whose part was widened
  double seconds = 0;
  // Joint covariance of the static blocks (for propagation), 6 rows per pose ([rotation rad, translation m])
  // and 18 per refined intrinsics block; where an unknown's rows start: its ParameterCovariance's offset.
  Eigen::MatrixXd static_covariance;
  std::vector<ParameterCovariance> parameters;  // every static unknown, in column order
  const BlockCovariance* Find(FrameId frame) const;
  const BlockCovariance* Find(const std::string& name) const;
  // A static unknown by (kind, owner) of the parameter table; null when it is none.
  const ParameterCovariance* Find(const std::string& kind, int owner) const;
  // The refined intrinsics' covariance of a camera (zero where held); all zero when they were not refined.
  Matrix18d Intrinsics(int camera) const;
};

// A covariance over the first rows a block reports (an intrinsics block: [fx, fy, cx, cy, distortion]) in
// the block's tangent space.
Eigen::MatrixXd TangentCovariance(const CovarianceBlock& block, const Eigen::MatrixXd& ambient);

// Covariance at a solution, against the problem and with the options it was solved with. `at_answer`: the
// normal equations the solve built at its answer (SolveResult::normal_equations), taken instead of evaluating
// them again where they hold what this covariance needs (no robust loss, the same eigenvalue threshold).
CovarianceReport ComputeCovariance(const SolveResult& result,
                                   const CovarianceOptions& options,
                                   std::shared_ptr<NormalEquations> at_answer = nullptr);

// The same information evaluated at given frame poses (e.g. the truth, for the Cramer-Rao bound), with the
// noise as declared and the dataset's intrinsics; no observation dropped, no robust loss. `set_unknowns`
// may set the other unknowns' values (a simulated arm's true DH corrections) before the evaluation.
CovarianceReport CovarianceAtPoses(const CellProblem& problem,
                                   const std::vector<Pose>& poses,
                                   const SolveOptions& solve_options,
                                   const NoiseModel* noise = nullptr,
                                   const std::function<void(ParameterTable*)>& set_unknowns = nullptr);

// Object origins, every corner of every target on an object or on world, and `points_in_object` (metres,
// object frame, for every object and session), in world coordinates with their covariance.
std::vector<PointUncertainty> PropagateToPoints(const CellProblem& problem,
                                                const std::vector<Pose>& poses,
                                                const CovarianceReport& covariance,
                                                const std::vector<Eigen::Vector3d>& points_in_object);

// Error of `estimate` against `truth` in the covariance's tangent: [rotation vector of est * truth^-1; t_est
// - t_truth].
Vector6d TangentError(const Pose& truth, const Pose& estimate);

// e^T C^-1 e over the components C gives a positive variance (held components carry none); nullopt when C is
// not positive definite on them.
std::optional<double> Nees(const Vector6d& error, const Matrix6d& covariance);

}  // namespace cellcal
