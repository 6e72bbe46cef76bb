// A residual family: one kind of observation or prior of the joint problem (the reprojection of target
// points, the robot's reported flange poses, the markers' CAD offsets, the intrinsics' prior, ...). The Ceres
// problem is built from a list of families; each registers the unknowns it adds (parameter_table.h), the
// noise groups its rows belong to (noise_groups.h), and adds its residual blocks on the table's blocks,
// saying what every row stands for. A new kind of observation is one new family (and its input);
// SolveOptions::families adds families beyond the built-in ones.
#pragma once

#include <ceres/problem.h>

#include <memory>
#include <vector>

#include "problems/cell_problem.h"
#include "solver/noise_groups.h"
#include "solver/parameter_table.h"
#include "solver/solve_options.h"

namespace cellcal {

// What the rows of one residual block stand for.
struct BlockRows {
  std::vector<int> group;  // per row: its noise group (an index into the problem's NoiseGroups; -1: none)
  std::vector<double>
      variance;  // per row: its variance in the group's unit (px^2, rad^2, m^2, or 1 for a factor)
  std::vector<double>
      oblique;  // per row: d variance / d (the group's oblique component), w - 1 (camera rows)
  // Reprojection: per point (two rows), the observations it stands for (one, or the views of a static scene
  // whose mean it is).
  std::vector<std::vector<int>> points;
  // `count` rows of one group, each of `variance`, with no oblique part.
  static BlockRows Uniform(int count, int group, double variance);
};

// kSolve: the problem Ceres minimises (under a robust loss, one block per view with the loss acting per point
// inside it); kAnalysis: the one whose Jacobian the covariance and the variance components read (under a
// robust loss, one block per point with Ceres' loss and its corrected Jacobian). Without a loss they are the
// same.
enum class BuildPurpose { kSolve, kAnalysis };

struct BuiltProblem {
  std::unique_ptr<ceres::Problem> problem;
  std::vector<ceres::ResidualBlockId> blocks;  // every residual block, in the order added
  std::vector<BlockRows> rows;                 // parallel to `blocks`
  // Per parameter block of the table: an unknown of this problem (not constant, in at least one residual).
  std::vector<bool> in_problem;
  bool shared_elimination = false;  // a residual holds two per-snapshot blocks
  NoiseGroups groups;               // the noise groups the rows name
  // The manifold of every table block in this problem (owned by the problem; null: Euclidean or constant).
  std::vector<const ceres::Manifold*> manifolds;
  // Whether a frame's pose is an unknown of this problem.
  bool FrameInProblem(FrameId frame) const { return in_problem[frame.index()]; }
};

// What a family sees while the problem is built, and the one way it adds a residual block.
class BuildContext {
 public:
  BuildContext(const CellProblem& problem,
               const SolveOptions& options,
               const NoiseModel& noise,
               ParameterTable* values,
               const std::vector<char>& dropped,
               BuildPurpose purpose,
               BuiltProblem* built);
  const CellProblem& problem;
  const SolveOptions& options;
  const NoiseModel& noise;
  ParameterTable& values;
  const std::vector<char>& dropped;  // per observation: left out
  const BuildPurpose purpose;
  const NoiseGroups& groups() const { return built_->groups; }
  // Whether a table block is held (constant in this problem).
  bool Constant(int block) const { return values.block(block).constant; }
  // Adds a residual block on the table's blocks `blocks` (in the cost's parameter order), its rows standing
  // for `rows` (one entry per row of the cost). The problem takes the cost and the loss.
  void AddResidualBlock(ceres::CostFunction* cost,
                        ceres::LossFunction* loss,
                        const std::vector<int>& blocks,
                        BlockRows rows);

 private:
  BuiltProblem* built_;
};

class ResidualFamily {
 public:
  virtual ~ResidualFamily() = default;
  virtual const char* name() const = 0;
  // The unknowns it adds beyond the frames' poses, with their starting values (`intrinsics`: each camera's
  // starting intrinsics).
  virtual void RegisterUnknowns(const CellProblem& problem,
                                const SolveOptions& options,
                                const std::vector<CameraIntrinsics>& intrinsics,
                                ParameterTable* table) const {}
  // The noise groups its rows belong to.
  virtual void RegisterNoiseGroups(const CellProblem& problem,
                                   const SolveOptions& options,
                                   NoiseGroups* groups) const {}
  virtual void AddResiduals(BuildContext* context) const = 0;
};

}  // namespace cellcal
