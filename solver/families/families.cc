// The list of residual families of a solve: the built-in ones, then the options' own (see families.h).
#include "solver/families/families.h"

namespace cellcal {

std::vector<std::shared_ptr<const ResidualFamily>> Families(const SolveOptions& options) {
  static const std::vector<std::shared_ptr<const ResidualFamily>> built_in = {
      IntrinsicsFamily(), ReprojectionFamily(), RobotPosePriorFamily(), MarkerPlacementPriorFamily(),
      ViewEffectFamily(), ClockOffsetFamily(),  KinematicsFamily()};
  std::vector<std::shared_ptr<const ResidualFamily>> out = built_in;
  out.insert(out.end(), options.families.begin(), options.families.end());
  return out;
}

NoiseGroups RegisterNoiseGroups(const CellProblem& problem, const SolveOptions& options) {
  NoiseGroups groups;
  for (const auto& family : Families(options)) family->RegisterNoiseGroups(problem, options, &groups);
  return groups;
}

}  // namespace cellcal
