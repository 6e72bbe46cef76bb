// Implementation of BuildProblem (see problem_builder.h) and of the context through which the residual
// families add their blocks.
#include "solver/problem_builder.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

namespace cellcal {

BlockRows BlockRows::Uniform(int count, int group, double variance) {
  BlockRows rows;
  rows.group.assign(count, group);
  rows.variance.assign(count, variance);
  rows.oblique.assign(count, 0.0);
  return rows;
}

BuildContext::BuildContext(const CellProblem& cp,
                           const SolveOptions& opt,
                           const NoiseModel& n,
                           ParameterTable* table,
                           const std::vector<char>& d,
                           BuildPurpose p,
                           BuiltProblem* built)
    : problem(cp), options(opt), noise(n), values(*table), dropped(d), purpose(p), built_(built) {}

void BuildContext::AddResidualBlock(ceres::CostFunction* cost,
                                    ceres::LossFunction* loss,
                                    const std::vector<int>& blocks,
                                    BlockRows rows) {
  std::vector<double*> params;
  int per_snapshot = 0;
  for (int b : blocks) {
    params.push_back(values.data(b));
    built_->in_problem[b] = !values.block(b).constant;
    per_snapshot += values.block(b).snapshot >= 0 && !values.block(b).constant;
  }
  built_->shared_elimination = built_->shared_elimination || per_snapshot > 1;
  built_->blocks.push_back(built_->problem->AddResidualBlock(cost, loss, params));
  built_->rows.push_back(std::move(rows));
}

double ViewForeshortening(const CellProblem& cp,
                          const TargetView& v,
                          const std::vector<Pose>& poses,
                          const NoiseModel& noise) {
  if (!noise.obliquity) return 1.0;
  const auto normal = cp.cell().targets[v.target].geometry.FrontNormal();
  if (!normal) return 1.0;
  const Pose camera_from_target =
      WorldFrom(v.camera_chain, poses).Inverse() * WorldFrom(v.target_chain, poses);
  const Eigen::Vector3d centre = camera_from_target * cp.PointInTarget(v.first);
  if (!(centre.norm() > 0)) return 1.0;
  return noise.Foreshortening(-(camera_from_target.rotation * *normal).dot(centre.normalized()));
}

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

}  // namespace cellcal
