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

struct BuiltProblem {
  std::unique_ptr<ceres::Problem> problem;
  std::vector<bool> frame_in_problem;  // per frame: a free block with at least one residual
  std::vector<PoseFreedom> freedom;    // per frame
  bool shared_elimination = false;     // a residual holds two per-snapshot blocks
  // The intrinsics manifold of each camera when intrinsics are refined (owned by the problem).
  std::vector<const IntrinsicsManifold*> intrinsics_manifold;
};

// `values` must outlive the problem (it points into them). `dropped` marks observations left out.
BuiltProblem BuildProblem(const CellProblem& problem,
                          const SolveOptions& options,
                          ParameterValues* values,
                          const std::vector<char>& dropped);

}  // namespace cellcal
