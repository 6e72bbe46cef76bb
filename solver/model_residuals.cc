// Implementation of the whole model's reprojection errors (see model_residuals.h): the clock offsets' and
// the view effects' corrections composed as the reprojection cost composes them.
#include "solver/model_residuals.h"

#include "problems/pose_block.h"
#include "solver/clock_offsets.h"

namespace cellcal {
namespace {

Pose PoseOfBlock(const double* b) {
  return Pose(Eigen::Quaterniond(b[0], b[1], b[2], b[3]), {b[4], b[5], b[6]});
}

bool HasKind(const ParameterTable& values, const ParameterKind& kind) {
  for (const ParameterBlock& b : values.blocks())
    if (b.kind == kind) return true;
  return false;
}

}  // namespace

std::vector<Pose> ViewCorrections(const CellProblem& cp, const ParameterTable& values) {
  std::vector<Pose> out(cp.views().size(), Pose::Identity());
  std::optional<ClockModel> clock;
  std::vector<Pose> poses;
  if (HasKind(values, kClockOffsetKind)) {
    SolveOptions on;  // the table holds offsets: the model that made them
    on.clock_offsets = SolveOptions::ClockOffsets::kOn;
    clock = ClockModelOf(cp, on);
    poses = values.Poses();
  }
  for (size_t v = 0; v < cp.views().size(); ++v) {
    const TargetView& view = cp.views()[v];
    if (clock && clock->view[v])
      if (const auto block = values.Find(kClockOffsetKind, cp.images()[view.image].camera))
        if (const auto motion = TargetTwist(cp, *clock, poses, static_cast<int>(v))) {
          const double dt = values.data(*block)[0];
          out[v] = ExpPose(dt * motion->twist + 0.5 * dt * dt * motion->rate);
        }
    if (const auto block = values.Find(kViewEffectKind, static_cast<int>(v))) {
      const Pose centre(Eigen::Quaterniond::Identity(), ViewCentre(cp, view));
      out[v] = out[v] * centre * PoseOfBlock(values.data(*block)) * centre.Inverse();
    }
  }
  return out;
}

std::vector<Eigen::Vector2d> ModelReprojectionErrors(const CellProblem& cp,
                                                     const ParameterTable& values,
                                                     const std::vector<CameraIntrinsics>& intrinsics) {
  const std::vector<Pose> corrections = ViewCorrections(cp, values);
  return ReprojectionErrors(cp, values.Poses(), intrinsics, &corrections);
}

}  // namespace cellcal
