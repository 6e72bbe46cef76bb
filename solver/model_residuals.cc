// Implementation of the whole model's reprojection errors (see model_residuals.h): a view's own effect and
// its camera's clock composed as the reprojection cost composes them (the effect, then the motion over the
// view's time or, with a rolling shutter, each point's row's time).
#include "solver/model_residuals.h"

#include <limits>
#include <optional>

#include "problems/pose_block.h"
#include "solver/clock_offsets.h"

namespace cellcal {
namespace {

Pose PoseOfBlock(const double* b) {
  return Pose(Eigen::Quaterniond(b[0], b[1], b[2], b[3]), {b[4], b[5], b[6]});
}

// What a view's prediction needs beyond its chain: the effect's correction, and its camera's clock.
struct ViewModel {
  Pose effect = Pose::Identity();
  std::optional<TargetMotion> motion;
  double dt = 0, line_time = 0, middle_row = 0;
  Pose At(double row) const {
    if (!motion) return effect;
    const double t = dt + line_time * (row - middle_row);
    return effect * ExpPose(t * motion->twist + 0.5 * t * t * motion->rate);
  }
};

std::vector<ViewModel> ViewModels(const CellProblem& cp, const ParameterTable& values, bool view_effects) {
  std::vector<ViewModel> out(cp.views().size());
  std::optional<ClockModel> clock;
  std::vector<Pose> poses;
  for (const ParameterBlock& b : values.blocks())
    if (b.kind == kClockOffsetKind) {
      SolveOptions on;  // the table holds offsets: the model that made them
      on.clock_offsets = SolveOptions::ClockOffsets::kOn;
      clock = ClockModelOf(cp, on);
      poses = values.Poses();
      break;
    }
  for (size_t v = 0; v < cp.views().size(); ++v) {
    const TargetView& view = cp.views()[v];
    ViewModel& m = out[v];
    if (const auto block = view_effects ? values.Find(kViewEffectKind, static_cast<int>(v)) : std::nullopt) {
      const Pose centre(Eigen::Quaterniond::Identity(), ViewCentre(cp, view));
      m.effect = centre * PoseOfBlock(values.data(*block)) * centre.Inverse();
    }
    if (!clock || !clock->view[v]) continue;
    const auto block = values.Find(kClockOffsetKind, cp.images()[view.image].camera);
    if (!block) continue;
    m.motion = TargetTwist(cp, *clock, poses, static_cast<int>(v));
    m.dt = values.data(*block)[0], m.line_time = values.data(*block)[1];
    m.middle_row = 0.5 * cp.cell().cameras[cp.images()[view.image].camera].intrinsics.height_px;
  }
  return out;
}

}  // namespace

std::vector<Pose> ViewCorrections(const CellProblem& cp, const ParameterTable& values) {
  const std::vector<ViewModel> models = ViewModels(cp, values, true);
  std::vector<Pose> out;
  for (size_t v = 0; v < models.size(); ++v) {
    const TargetView& view = cp.views()[v];
    double row = 0;  // the view's mean observed row
    for (int i = view.first; i < view.end; ++i) row += cp.observations()[i].v_px / view.size();
    out.push_back(models[v].At(row));
  }
  return out;
}

std::vector<Eigen::Vector2d> ModelReprojectionErrors(const CellProblem& cp,
                                                     const ParameterTable& values,
                                                     const std::vector<CameraIntrinsics>& intrinsics,
                                                     bool view_effects) {
  const std::vector<ViewModel> models = ViewModels(cp, values, view_effects);
  const std::vector<Pose> poses = values.Poses();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Eigen::Vector2d> out(cp.num_observations(), Eigen::Vector2d(nan, nan));
  for (size_t v = 0; v < cp.views().size(); ++v) {
    const TargetView& view = cp.views()[v];
    const CameraIntrinsics& in = intrinsics[cp.images()[view.image].camera];
    const Pose camera_from_target =
        WorldFrom(view.camera_chain, poses).Inverse() * WorldFrom(view.target_chain, poses);
    for (int i = view.first; i < view.end; ++i) {
      const Observation& o = cp.observations()[i];
      Eigen::Vector2d uv;
      if (Project(in, camera_from_target * models[v].At(o.v_px) * cp.PointInTarget(i), &uv))
        out[i] = Eigen::Vector2d(o.u_px - uv[0], o.v_px - uv[1]);
    }
  }
  return out;
}

}  // namespace cellcal
