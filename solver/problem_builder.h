// Builds the Ceres problem of the joint bundle adjustment from a dataset and the current values of its
// unknowns: parameter blocks with their manifolds, reprojection residuals (one block per target seen in one
// image, or one per point under a robust loss), robot pose priors, CAD priors and intrinsics priors. Shared
// by the solver and by the covariance, which must see exactly the same problem.
#pragma once

#include <ceres/problem.h>

#include <array>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "problems/cell.h"
#include "problems/pose_block.h"
#include "problems/residuals.h"
#include "solver/bundle_adjustment.h"
#include "solver/initialize.h"

namespace cellcal {

using IntrinsicsBlock = std::array<double, kIntrinsicsBlockSize>;
IntrinsicsBlock ToIntrinsicsBlock(const CameraIntrinsics& in);
CameraIntrinsics FromIntrinsicsBlock(const IntrinsicsBlock& b, CameraIntrinsics in);

struct BuiltProblem {
  std::unique_ptr<ceres::Problem> problem;
  std::set<double*> per_snapshot_blocks;  // free flange and board poses
  bool shared_elimination = false;        // a residual holds two per-snapshot blocks
};

// `blocks` and `intrinsics` must outlive the problem (it points into them).
BuiltProblem BuildProblem(const Dataset& d,
                          const SolveOptions& opt,
                          const std::vector<FrameInfo>& infos,
                          std::map<std::string, PoseBlock>* blocks,
                          std::vector<IntrinsicsBlock>* intrinsics,
                          const std::vector<bool>& dropped);

}  // namespace cellcal
