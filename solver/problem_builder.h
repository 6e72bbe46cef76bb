// Builds the Ceres problem of the joint bundle adjustment from a CellProblem and the current values of its
// unknowns: parameter blocks with their manifolds (exactly known components held by the manifold),
// reprojection residuals (one block per target view, or one per point under a robust loss), robot pose
// priors, CAD priors and intrinsics priors. Shared by the solver and by the covariance, which must see
// exactly the same problem.
#pragma once

#include <ceres/problem.h>

#include <array>
#include <memory>
#include <vector>

#include "problems/cell_problem.h"
#include "problems/manifolds.h"
#include "problems/pose_block.h"
#include "problems/residuals.h"
#include "solver/bundle_adjustment.h"
#include "solver/noise.h"

namespace cellcal {

using IntrinsicsBlock = std::array<double, kIntrinsicsBlockSize>;
IntrinsicsBlock ToIntrinsicsBlock(const CameraIntrinsics& in);
CameraIntrinsics FromIntrinsicsBlock(const IntrinsicsBlock& b, CameraIntrinsics in);

// The values Ceres works on: a pose block per frame of the problem, an intrinsics block per camera.
struct ParameterValues {
  std::vector<PoseBlock> poses;
  std::vector<IntrinsicsBlock> intrinsics;
  ParameterValues(const std::vector<Pose>& poses, const std::vector<CameraIntrinsics>& intrinsics);
  std::vector<Pose> Poses() const;
  std::vector<CameraIntrinsics> Intrinsics(const Cell& cell) const;
};

// Which components of a frame's pose the problem estimates: none for a constant frame; the robot's and the
// CAD prior's exactly known components are held.
PoseFreedom FrameFreedom(const CellProblem& problem, FrameId frame);

// The noise groups, numbered: one per camera, then robot rotation, robot translation, robot (a full
// covariance, one factor), CAD rotation, CAD translation.
int NumNoiseGroups(int num_cameras);
int NoiseGroupIndex(NoiseGroupKind kind, int camera, int num_cameras);

// How foreshortened a view's target is under `poses`: 1 / cos^2 of the view angle (1 without the obliquity
// model).
double ViewForeshortening(const CellProblem& problem,
                          const TargetView& view,
                          const std::vector<Pose>& poses,
                          const NoiseModel& noise);

// What the rows of one residual block stand for.
struct BlockRows {
  std::vector<int> group;  // per row: its noise group (-1: none, an intrinsics prior)
  std::vector<double>
      variance;  // per row: its variance in the group's unit (px^2, rad^2, m^2, or 1 for a factor)
  std::vector<double>
      oblique;  // per row: d variance / d (the group's oblique component), w - 1 (camera rows)
  // Reprojection: per point (two rows), the observations it stands for (one, or the views of a static scene
  // whose mean it is).
  std::vector<std::vector<int>> points;
};

struct BuiltProblem {
  std::unique_ptr<ceres::Problem> problem;
  std::vector<ceres::ResidualBlockId> blocks;  // every residual block, in the order added
  std::vector<BlockRows> rows;                 // parallel to `blocks`
  std::vector<bool> frame_in_problem;          // per frame: a free block with at least one residual
  std::vector<PoseFreedom> freedom;            // per frame
  bool shared_elimination = false;             // a residual holds two per-snapshot blocks
  // The intrinsics manifold of each camera when intrinsics are refined (owned by the problem).
  std::vector<const IntrinsicsManifold*> intrinsics_manifold;
};

// `values` must outlive the problem (it points into them). `dropped` marks observations left out. A static
// scene seen in several views enters as one residual per corner on the mean of its detections, with the
// variance of that mean under `noise`.
// kSolve: the problem Ceres minimises (under a robust loss, one block per view with the loss acting per point
// inside it); kAnalysis: the one whose Jacobian the covariance and the variance components read (under a
// robust loss, one block per point with Ceres' loss and its corrected Jacobian). Without a loss they are the
// same.
enum class BuildPurpose { kSolve, kAnalysis };
BuiltProblem BuildProblem(const CellProblem& problem,
                          const SolveOptions& options,
                          const NoiseModel& noise,
                          ParameterValues* values,
                          const std::vector<char>& dropped,
                          BuildPurpose purpose = BuildPurpose::kAnalysis);

}  // namespace cellcal
