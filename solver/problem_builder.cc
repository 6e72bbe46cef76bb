// Implementation of BuildProblem and RegisterUnknowns (see problem_builder.h): the table's blocks in a new
// Ceres problem, then every family's residual blocks.
#include "solver/problem_builder.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include "problems/pose_block.h"
#include "solver/families/families.h"

namespace cellcal {
namespace {

const std::vector<std::string> kPoseRows = {"rx", "ry", "rz", "tx", "ty", "tz"};

// A pose block's tangent as reported, [rotation rad; translation m] in the parent frame: Ceres' quaternion
// tangent is half the rotation vector.
Eigen::MatrixXd PoseReportedFromTangent(const PoseFreedom& freedom) {
  const std::vector<int> axes = freedom.Axes();
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(6, static_cast<int>(axes.size()));
  for (size_t j = 0; j < axes.size(); ++j) m(axes[j], static_cast<int>(j)) = axes[j] < 3 ? 2.0 : 1.0;
  return m;
}

}  // namespace

BuiltProblem BuildProblem(const CellProblem& cp,
                          const SolveOptions& opt,
                          const NoiseModel& noise,
                          ParameterTable* values,
                          const std::vector<char>& dropped,
                          BuildPurpose purpose) {
  CHECK_EQ(static_cast<int>(dropped.size()), cp.num_observations());
  BuiltProblem built;
  built.problem = std::make_unique<ceres::Problem>();
  built.groups = RegisterNoiseGroups(cp, opt);
  built.manifolds.assign(values->size(), nullptr);
  built.in_problem.assign(values->size(), false);
  for (int i = 0; i < values->size(); ++i) {
    const ParameterBlock& b = values->block(i);
    if (b.constant) {
      built.problem->AddParameterBlock(values->data(i), b.ambient);
      built.problem->SetParameterBlockConstant(values->data(i));
      continue;
    }
    ceres::Manifold* manifold = b.new_manifold ? b.new_manifold() : nullptr;
    built.problem->AddParameterBlock(values->data(i), b.ambient, manifold);
    built.manifolds[i] = manifold;
  }
  BuildContext context(cp, opt, noise, values, dropped, purpose, &built);
  for (const auto& family : Families(opt)) family->AddResiduals(&context);
  return built;
}

ParameterTable RegisterUnknowns(const CellProblem& cp,
                                const SolveOptions& options,
                                const std::vector<Pose>& poses,
                                const std::vector<CameraIntrinsics>& intrinsics,
                                const ParameterTable* previous) {
  ParameterTable table;
  for (int i = 0; i < cp.num_frames(); ++i) {
    const FrameInfo& f = cp.frame(FrameId(i));
    const PoseFreedom freedom = FrameFreedom(cp, FrameId(i));
    ParameterBlock b;
    b.kind = kPoseKind;
    b.owner = i;
    b.label = f.name;
    b.ambient = kPoseBlockSize;
    b.snapshot = f.per_snapshot() ? f.snapshot : -1;
    b.constant = freedom.None();
    if (!b.constant) b.new_manifold = [freedom] { return NewPoseManifold(freedom); };
    b.row_names = kPoseRows;
    b.reported_from_tangent = [freedom](const double*, const ceres::Manifold*) {
      return PoseReportedFromTangent(freedom);
    };
    const PoseBlock values = ToBlock(poses[i]);
    table.Add(std::move(b), std::vector<double>(values.begin(), values.end()));
  }
  for (const auto& family : Families(options)) family->RegisterUnknowns(cp, options, intrinsics, &table);
  if (previous) table.CopyValuesFrom(*previous);
  return table;
}

}  // namespace cellcal
