// Uncertainty of a solution: the covariance of every estimated block, computed by accumulating J^T J block by
// block and eliminating the per-snapshot blocks (flange and board poses) by their Schur complement, so that
// it scales to a million observations; observability from the eigenvalues of that complement; propagation to
// points users act on; and the consistency figures (NEES) that Monte Carlo checks.
//
// Tangent convention (docs/uncertainty.md): a pose's covariance is 6x6 over [rotation (rad), translation
// (m)], both in the PARENT frame: pose' = (Exp(theta) * R, t + dt). Ceres' quaternion tangent is half the
// rotation vector; it is converted here, so the rotation block is in radians.
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "problems/cell.h"
#include "solver/bundle_adjustment.h"

namespace cellcal {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct BlockCovariance {
  std::string name;
  FrameKind kind = FrameKind::kCamera;
  std::string parent;
  bool per_snapshot = false;
  Matrix6d covariance = Matrix6d::Zero();  // [rotation rad, translation m], parent frame
  Eigen::Vector3d sigma_rotation_deg() const;
  Eigen::Vector3d sigma_translation_mm() const;
};

struct StrongCorrelation {
  std::string a, b;  // "camera/arm.tz"
  double rho = 0;
};

// A 3-D point and its covariance, for what users act on.
struct PointUncertainty {
  std::string name;            // "object/box@session_0:origin", "target/box_m0@session_0:corner 2", ...
  Eigen::Vector3d position_m;  // in world (the robot base)
  Eigen::Matrix3d covariance;  // m^2
  Eigen::Vector3d sigma_mm() const;
  Eigen::Vector3d ellipsoid95_semi_axes_mm() const;  // sorted descending
};

struct CovarianceOptions {
  bool noise_known = false;  // scale by the declared noise (variance factor 1), not by s0^2
  double eigen_threshold =
      1e-9;  // relative eigenvalue (after scaling to unit diagonal) below which a direction is unobservable
  bool per_snapshot = true;  // also report flange and board covariances
};

struct CovarianceReport {
  bool observable = false;
  double variance_factor = 1.0;           // s0^2 applied (1 with noise_known)
  std::vector<std::string> unobservable;  // what is not determined, and why, in words
  std::vector<BlockCovariance> blocks;    // static blocks first, then per-snapshot ones
  std::vector<StrongCorrelation> strong;  // |rho| > 0.95 between parameters of different blocks
  double seconds = 0;
  // Joint covariance of the static blocks (for propagation): names and their offsets (6 per pose).
  Eigen::MatrixXd static_covariance;
  std::map<std::string, int> static_offset;
  const BlockCovariance* Find(const std::string& name) const;
};

// Covariance at the solution `result` of `dataset` (as SolveBundleAdjustment returned it, with the same
// options).
CovarianceReport ComputeCovariance(const Dataset& dataset,
                                   const SolveResult& result,
                                   const SolveOptions& solve_options,
                                   const CovarianceOptions& options);

// The same information evaluated at given frame values (e.g. the truth, for the Cramer-Rao bound), with the
// noise as declared in the dataset.
CovarianceReport CovarianceAtFrames(const Dataset& dataset,
                                    const FrameSet& frames,
                                    const SolveOptions& solve_options);

// Object origins, every corner of every target on an object or on world, and `points_in_object` (metres,
// object frame, for every object and session), in world coordinates with their covariance.
std::vector<PointUncertainty> PropagateToPoints(const Dataset& dataset,
                                                const FrameSet& frames,
                                                const CovarianceReport& cov,
                                                const std::vector<Eigen::Vector3d>& points_in_object);

// Error of `estimate` against `truth` in the covariance's tangent: [rotation vector of est * truth^-1 ; t_est
// - t_truth].
Vector6d TangentError(const Pose& truth, const Pose& estimate);

}  // namespace cellcal
