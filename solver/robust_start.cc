// The robust start of a solve (see robust_start.h): the outlier set at a solution, the cameras' robust pixel
// scales, a second opinion on every free camera, misplaced cameras placed again, and declared camera noise
// that the pixels contradict restarted from their robust scale.
#include "solver/robust_start.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>

#include "problems/pose_block.h"
#include "solver/model_residuals.h"
#include "solver/problem_builder.h"

namespace cellcal {
namespace {

// Per camera, a robust scale of its pixel errors at a robust solution: sqrt(median |e|^2 / 1.386), the
// median of a chi-square with 2 degrees of freedom; 0 for a camera with fewer than 20 points.
std::vector<double> RobustScales(const CellProblem& cp,
                                 const ParameterTable& values,
                                 const std::vector<char>& dropped) {
  const auto errors = ModelReprojectionErrors(cp, values, values.Intrinsics(DeclaredIntrinsics(cp.cell())));
  std::vector<std::vector<double>> squared(cp.num_cameras());
  for (int i = 0; i < cp.num_observations(); ++i)
    if (!dropped[i] && std::isfinite(errors[i].x()))
      squared[cp.observations()[i].camera].push_back(errors[i].squaredNorm());
  std::vector<double> out(cp.num_cameras(), 0.0);
  for (int c = 0; c < cp.num_cameras(); ++c) {
    std::vector<double>& v = squared[c];
    if (v.size() < 20) continue;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    out[c] = std::sqrt(v[v.size() / 2] / 1.386);
  }
  return out;
}

// A scatter no detector has: the solve put the camera in a wrong place (a first pose from too few votes,
// among outliers), not a noise to be learned.
bool Misplaced(const RobustStartOptions& opt, double robust_px, double declared_px) {
  return robust_px > std::max(opt.misplaced_px, opt.misplaced_ratio * declared_px);
}

void SetPose(ParameterTable* values, FrameId frame, const Pose& pose) {
  const PoseBlock block = ToBlock(pose);
  std::copy(block.begin(), block.end(), values->pose(frame));
}

// The frames a second opinion places again for camera `c`: the camera and the free boards it sees.
std::vector<FrameId> PlacedAgain(const CellProblem& cp, const std::vector<PnpMeasurement>& ms, int c) {
  std::vector<FrameId> again = {cp.CameraFrame(c)};
  for (const PnpMeasurement& m : ms)
    if (m.camera == c && !m.group_mount.IsWorld() && cp.frame(m.group_mount).kind == FrameKind::kBoard &&
        !cp.frame(m.group_mount).constant)
      again.push_back(m.group_mount);
  return again;
}

// One camera's second opinion: true when the robust solve from where its views put it found a lower cost
// (the values and the cost then replaced).
bool SecondOpinionOn(SolveState* s, const NoiseModel& noise, const std::vector<PnpMeasurement>& ms, int c) {
  const CellProblem& cp = s->problem;
  const FrameId camera = cp.CameraFrame(c);
  const std::vector<Pose> poses = s->values.Poses();
  std::vector<std::optional<Pose>> given(poses.begin(), poses.end());
  const std::vector<FrameId> again = PlacedAgain(cp, ms, c);
  for (FrameId f : again) given[f.index()].reset();
  const Initialization init = InitializeFrom(cp, ms, given, s->InitOptionsOfSolve());
  if (!init.undetermined.empty() || !init.poses[camera.index()]) return false;
  const Pose& now = poses[camera.index()];
  const Pose& other = *init.poses[camera.index()];
  const double angle = RotationAngle(now.rotation.conjugate() * other.rotation);
  const double distance = (now.translation - other.translation).norm();
  const RobustStartOptions& opt = s->options.robust_start;
  if (angle < DegToRad(opt.second_opinion_deg) && distance < opt.second_opinion_m) return false;
  VLOG(1) << "second opinion: camera/" << cp.cell().cameras[c].name << " placed again " << RadToDeg(angle)
          << " deg, " << distance << " m away: solving from there";
  ParameterTable trial = s->values;
  for (FrameId f : again) SetPose(&trial, f, *init.poses[f.index()]);
  const Round r = SolveOnce(cp, s->robust, noise, &trial, s->dropped, kTrialSolve);
  double& cost = s->result.final_cost;
  if (!r.summary.IsSolutionUsable() || !(r.summary.final_cost < cost * (1 - 1e-6))) return false;
  s->result.initialization_log.push_back(
      "camera/" + cp.cell().cameras[c].name +
      ": placed again from its views at the first solution, the solve found a lower cost (" +
      std::to_string(r.summary.final_cost) + " < " + std::to_string(cost) + "): kept");
  VLOG(1) << s->result.initialization_log.back();
  s->values = std::move(trial);
  cost = r.summary.final_cost;
  return true;
}

}  // namespace

std::vector<char> Outliers(const CellProblem& cp,
                           const ParameterTable& values,
                           const NoiseModel& noise,
                           double k) {
  const std::vector<Pose> poses = values.Poses();
  const auto errors = ModelReprojectionErrors(cp, values, values.Intrinsics(DeclaredIntrinsics(cp.cell())));
  std::vector<char> out(cp.num_observations(), 0);
  for (const TargetView& v : cp.views()) {
    // One detection of a static scene errs by its persistent and its per-frame part; a view of its own by
    // the camera's own-view noise, which can be far smaller (e.g. a moving target seen sharper).
    const CameraNoise& camera = noise.cameras[cp.images()[v.image].camera];
    const double w = ViewForeshortening(cp, v, poses, noise);
    const double sigma = std::sqrt(v.scene >= 0 ? camera.MeanVariance(1, w) : camera.ViewVariance(w));
    for (int i = v.first; i < v.end; ++i) {
      const double e = errors[i].norm();
      out[i] = !std::isfinite(e) || e / sigma > k;
    }
  }
  return out;
}

// Under heavy noise, a first pose from a few ambiguous planar views can lead the solve into a wrong minimum
// that fits every pixel only a little worse: hence a second opinion, by the consensus of the views' pixels.
bool SecondOpinionOnCameras(SolveState* s, const NoiseModel& noise) {
  const CellProblem& cp = s->problem;
  // The images' PnP of the initialisation when it measured these observations, else measured again.
  // (Snapshots outside a learning subset are left out of the solve, not of the measurements.)
  bool none_dropped = true;
  for (size_t i = 0; i < s->dropped.size() && none_dropped; ++i)
    none_dropped = !s->dropped[i] || s->subsample.Excludes(static_cast<int>(i));
  const std::vector<PnpMeasurement> ms = none_dropped && !s->measured.empty()
                                             ? s->measured
                                             : MeasureImages(cp, s->dropped, s->InitOptionsOfSolve());
  bool replaced = false;
  for (int pass = 0; pass < 2; ++pass) {
    bool improved = false;
    for (int c = 0; c < cp.num_cameras(); ++c)
      if (!cp.frame(cp.CameraFrame(c)).constant && SecondOpinionOn(s, noise, ms, c))
        improved = replaced = true;
    if (!improved) break;
  }
  return replaced;
}

bool ReplaceMisplacedCameras(SolveState* s) {
  const CellProblem& cp = s->problem;
  const std::vector<double> scales = RobustScales(cp, s->values, s->dropped);
  const std::vector<Pose> poses = s->values.Poses();
  std::vector<std::optional<Pose>> given(poses.begin(), poses.end());
  std::vector<int> misplaced;
  for (int c = 0; c < cp.num_cameras(); ++c) {
    const FrameId f = cp.CameraFrame(c);
    if (scales[c] == 0 || cp.frame(f).constant ||
        !Misplaced(s->options.robust_start, scales[c], s->noise.cameras[c].image_px))
      continue;
    given[f.index()].reset();
    misplaced.push_back(c);
  }
  if (misplaced.empty()) return false;
  const InitOptions init_options = s->InitOptionsOfSolve();
  const Initialization init = InitializeFrom(cp, MeasureImages(cp, {}, init_options), given, init_options);
  bool moved = false;
  for (int c : misplaced) {
    const FrameId f = cp.CameraFrame(c);
    if (!init.poses[f.index()]) continue;
    SetPose(&s->values, f, *init.poses[f.index()]);
    s->result.initialization_log.push_back("camera/" + cp.cell().cameras[c].name + ": its pixels scattered " +
                                           std::to_string(scales[c]) +
                                           " px at the first solution: placed again from all its views");
    moved = true;
  }
  return moved;
}

// So that a noise declared 10x too small does not make every point an outlier. A misplaced camera is left
// alone.
void RescaleRobustly(SolveState* s) {
  const CellProblem& cp = s->problem;
  const RobustStartOptions& opt = s->options.robust_start;
  const std::vector<double> scales = RobustScales(cp, s->values, s->dropped);
  for (int c = 0; c < cp.num_cameras(); ++c) {
    const double robust = scales[c];
    CameraNoise& n = s->noise.cameras[c];
    if (robust == 0 || (robust > n.image_px / opt.rescale_ratio && robust < opt.rescale_ratio * n.image_px) ||
        Misplaced(opt, robust, n.image_px))
      continue;
    s->result.initialization_log.push_back(
        "camera/" + cp.cell().cameras[c].name + ": the pixels scatter " + std::to_string(robust) +
        " px, not the " + std::to_string(n.image_px) + " px assumed: restarted from the robust scale");
    // The static scenes' persistent part, a component of its own once estimated, scales with it.
    if (n.static_persistent_px) *n.static_persistent_px *= std::max(robust, n.frame_px) / n.image_px;
    n.image_px = std::max(robust, n.frame_px);
    VLOG(1) << s->result.initialization_log.back();
  }
}

}  // namespace cellcal
