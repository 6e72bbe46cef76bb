// Implementation of BuildProblem (see problem_builder.h).
#include "solver/problem_builder.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <algorithm>

namespace cellcal {

IntrinsicsBlock ToIntrinsicsBlock(const CameraIntrinsics& in) {
  IntrinsicsBlock b{};
  b[0] = in.fx_px, b[1] = in.fy_px, b[2] = in.cx_px, b[3] = in.cy_px;
  for (size_t i = 0; i < in.distortion.size(); ++i) b[4 + i] = in.distortion[i];
  return b;
}

CameraIntrinsics FromIntrinsicsBlock(const IntrinsicsBlock& b, CameraIntrinsics in) {
  in.fx_px = b[0], in.fy_px = b[1], in.cx_px = b[2], in.cy_px = b[3];
  for (size_t i = 0; i < in.distortion.size(); ++i) in.distortion[i] = b[4 + i];
  return in;
}

ParameterValues::ParameterValues(const std::vector<Pose>& p, const std::vector<CameraIntrinsics>& in) {
  for (const Pose& pose : p) poses.push_back(ToBlock(pose));
  for (const CameraIntrinsics& c : in) intrinsics.push_back(ToIntrinsicsBlock(c));
}

std::vector<Pose> ParameterValues::Poses() const {
  std::vector<Pose> out;
  for (const PoseBlock& b : poses) out.push_back(FromBlock(b.data()));
  return out;
}

std::vector<CameraIntrinsics> ParameterValues::Intrinsics(const Cell& cell) const {
  std::vector<CameraIntrinsics> out;
  for (size_t c = 0; c < cell.cameras.size(); ++c)
    out.push_back(FromIntrinsicsBlock(intrinsics[c], cell.cameras[c].intrinsics));
  return out;
}

PoseFreedom FrameFreedom(const CellProblem& problem, FrameId id) {
  const FrameInfo& f = problem.frame(id);
  PoseFreedom none;
  none.rotation = false;
  none.translation = {false, false, false};
  if (f.constant) return none;
  if (f.kind == FrameKind::kFlange) return FreedomFromCovariance(problem.cell().robot.NoiseCovariance());
  if (f.kind == FrameKind::kTarget && problem.cell().targets[f.target].prior == OffsetPrior::kPrior)
    return FreedomFromCovariance(problem.cell().targets[f.target].PriorCovariance());
  return PoseFreedom();
}

namespace {

ceres::LossFunction* NewLoss(const SolveOptions& opt, double pixel_sigma) {
  // The loss acts on whitened residuals: its scale in units of the camera's sigma.
  const double s = opt.loss_scale_unit == SolveOptions::LossScaleUnit::kPixels ? opt.loss_scale / pixel_sigma
                                                                               : opt.loss_scale;
  if (opt.loss == SolveOptions::Loss::kHuber) return new ceres::HuberLoss(s);
  return new ceres::CauchyLoss(s);
}

}  // namespace

BuiltProblem BuildProblem(const CellProblem& cp,
                          const SolveOptions& opt,
                          ParameterValues* values,
                          const std::vector<char>& dropped) {
  const Cell& cell = cp.cell();
  CHECK_EQ(static_cast<int>(values->poses.size()), cp.num_frames());
  CHECK_EQ(static_cast<int>(dropped.size()), cp.num_observations());
  BuiltProblem built;
  built.problem = std::make_unique<ceres::Problem>();
  ceres::Problem& problem = *built.problem;
  if (opt.refine_intrinsics)
    for (int c = 0; c < cp.num_cameras(); ++c) {
      const CameraIntrinsics& in = cell.cameras[c].intrinsics;
      // Coefficients beyond the camera's model stay 0.
      std::vector<int> held = opt.held_intrinsics;
      for (int i = 4 + static_cast<int>(in.distortion.size()); i < kIntrinsicsBlockSize; ++i)
        held.push_back(i);
      auto* manifold = new IntrinsicsManifold(held, opt.fix_aspect_ratio, in.fx_px / in.fy_px);
      problem.AddParameterBlock(values->intrinsics[c].data(), kIntrinsicsBlockSize, manifold);
      built.intrinsics_manifold.push_back(manifold);
      if (const auto& s = cell.cameras[c].intrinsics_sigma)
        problem.AddResidualBlock(
            IntrinsicsPriorResidual::Create(in, s->focal_px, s->center_px, s->distortion), nullptr,
            values->intrinsics[c].data());
    }
  built.freedom.resize(cp.num_frames());
  std::vector<bool> per_snapshot(cp.num_frames(), false);
  for (int i = 0; i < cp.num_frames(); ++i) {
    const FrameId id(i);
    double* b = values->poses[i].data();
    built.freedom[i] = FrameFreedom(cp, id);
    if (built.freedom[i].None()) {
      problem.AddParameterBlock(b, kPoseBlockSize);
      problem.SetParameterBlockConstant(b);
    } else {
      problem.AddParameterBlock(b, kPoseBlockSize, NewPoseManifold(built.freedom[i]));
      per_snapshot[i] = cp.frame(id).per_snapshot();
    }
  }
  for (const TargetView& v : cp.views()) {
    std::vector<Eigen::Vector3d> pts;
    std::vector<Eigen::Vector2d> uv;
    for (int i = v.first; i < v.end; ++i) {
      if (dropped[i]) continue;
      pts.push_back(cp.PointInTarget(i));
      uv.emplace_back(cp.observations()[i].u_px, cp.observations()[i].v_px);
    }
    if (pts.empty()) continue;
    const int camera = cp.images()[v.image].camera;
    const Camera& cam = cell.cameras[camera];
    // A mount both sides share (the flange of one snapshot) cancels out.
    const bool cancels = v.SharesMount();
    std::vector<double*> params;
    int per_snapshot_blocks = 0;
    auto add = [&](FrameId f) {
      params.push_back(values->poses[f.index()].data());
      per_snapshot_blocks += per_snapshot[f.index()];
    };
    if (!cancels && !v.camera_chain.mount.IsWorld()) add(v.camera_chain.mount);
    add(v.camera_chain.frame);
    if (!cancels && !v.target_chain.mount.IsWorld()) add(v.target_chain.mount);
    add(v.target_chain.frame);
    if (opt.refine_intrinsics) params.push_back(values->intrinsics[camera].data());
    built.shared_elimination = built.shared_elimination || per_snapshot_blocks > 1;
    const int camera_blocks = (cancels || v.camera_chain.mount.IsWorld()) ? 1 : 2;
    const int target_blocks = (cancels || v.target_chain.mount.IsWorld()) ? 1 : 2;
    if (opt.loss == SolveOptions::Loss::kNone) {
      problem.AddResidualBlock(CreateReprojectionCost(camera_blocks, target_blocks, opt.refine_intrinsics,
                                                      cam.intrinsics, cam.pixel_noise_px, pts, uv),
                               nullptr, params);
      continue;
    }
    // A robust loss acts on a whole residual block: one block per point, so that one bad corner is
    // down-weighted alone.
    for (size_t k = 0; k < pts.size(); ++k)
      problem.AddResidualBlock(CreateReprojectionCost(camera_blocks, target_blocks, opt.refine_intrinsics,
                                                      cam.intrinsics, cam.pixel_noise_px, {pts[k]}, {uv[k]}),
                               NewLoss(opt, cam.pixel_noise_px), params);
  }
  // Robot pose priors: the controller's report is a measurement with the declared repeatability.
  const PoseWhitening robot_whitening = WhiteningOf(cell.robot.NoiseCovariance());
  // Marker offsets from CAD, within the placement tolerance.
  for (int i = 0; i < cp.num_frames(); ++i) {
    const FrameInfo& f = cp.frame(FrameId(i));
    if (built.freedom[i].None()) continue;
    double* b = values->poses[i].data();
    if (f.kind == FrameKind::kFlange)
      problem.AddResidualBlock(PosePriorResidual::Create(*f.given, robot_whitening), nullptr, b);
    if (f.kind == FrameKind::kTarget && cell.targets[f.target].prior == OffsetPrior::kPrior)
      problem.AddResidualBlock(
          PosePriorResidual::Create(*f.given, WhiteningOf(cell.targets[f.target].PriorCovariance())), nullptr,
          b);
  }
  built.frame_in_problem.assign(cp.num_frames(), false);
  for (int i = 0; i < cp.num_frames(); ++i) {
    double* b = values->poses[i].data();
    if (problem.IsParameterBlockConstant(b)) continue;
    std::vector<ceres::ResidualBlockId> blocks;
    problem.GetResidualBlocksForParameterBlock(b, &blocks);
    built.frame_in_problem[i] = !blocks.empty();
  }
  return built;
}

}  // namespace cellcal
