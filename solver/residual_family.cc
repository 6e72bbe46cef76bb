// The context through which a residual family adds its blocks (see residual_family.h).
#include "solver/residual_family.h"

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

}  // namespace cellcal
