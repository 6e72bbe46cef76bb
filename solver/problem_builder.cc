// Implementation of BuildProblem (see problem_builder.h).
#include "solver/problem_builder.h"

#include <ceres/ceres.h>
#include <ceres/manifold.h>
#include <ceres/product_manifold.h>

#include <algorithm>

namespace cellcal {
namespace {

using PoseManifold = ceres::ProductManifold<ceres::QuaternionManifold, ceres::EuclideanManifold<3>>;

// Sigmas of a prior; a zero component is held almost exact rather than dividing by zero.
constexpr double kMinSigma = 1e-9;

ceres::CostFunction* MakeReprojection(int cam_blocks,
                                      int tgt_blocks,
                                      bool intrinsics,
                                      const CameraIntrinsics& in,
                                      double sigma,
                                      std::vector<Eigen::Vector3d> pts,
                                      std::vector<Eigen::Vector2d> uv) {
  if (intrinsics) {
    if (cam_blocks == 1 && tgt_blocks == 1)
      return ReprojectionResidual<1, 1, true>::Create(in, sigma, std::move(pts), std::move(uv));
    if (cam_blocks == 1 && tgt_blocks == 2)
      return ReprojectionResidual<1, 2, true>::Create(in, sigma, std::move(pts), std::move(uv));
    if (cam_blocks == 2 && tgt_blocks == 1)
      return ReprojectionResidual<2, 1, true>::Create(in, sigma, std::move(pts), std::move(uv));
    return ReprojectionResidual<2, 2, true>::Create(in, sigma, std::move(pts), std::move(uv));
  }
  if (cam_blocks == 1 && tgt_blocks == 1)
    return ReprojectionResidual<1, 1>::Create(in, sigma, std::move(pts), std::move(uv));
  if (cam_blocks == 1 && tgt_blocks == 2)
    return ReprojectionResidual<1, 2>::Create(in, sigma, std::move(pts), std::move(uv));
  if (cam_blocks == 2 && tgt_blocks == 1)
    return ReprojectionResidual<2, 1>::Create(in, sigma, std::move(pts), std::move(uv));
  return ReprojectionResidual<2, 2>::Create(in, sigma, std::move(pts), std::move(uv));
}

}  // namespace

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

BuiltProblem BuildProblem(const Dataset& d,
                          const SolveOptions& opt,
                          const std::vector<FrameInfo>& infos,
                          std::map<std::string, PoseBlock>* blocks,
                          std::vector<IntrinsicsBlock>* intrinsics,
                          const std::vector<bool>& dropped) {
  const Cell& cell = d.cell;
  BuiltProblem built;
  built.problem = std::make_unique<ceres::Problem>();
  ceres::Problem& problem = *built.problem;
  std::set<double*>& per_snapshot_blocks = built.per_snapshot_blocks;
  if (opt.refine_intrinsics)
    for (size_t c = 0; c < cell.cameras.size(); ++c) {
      // Coefficients beyond the camera's model stay 0.
      std::vector<int> held = opt.held_intrinsics;
      for (int i = 4 + static_cast<int>(cell.cameras[c].intrinsics.distortion.size());
           i < kIntrinsicsBlockSize; ++i)
        if (std::find(held.begin(), held.end(), i) == held.end()) held.push_back(i);
      problem.AddParameterBlock(
          (*intrinsics)[c].data(), kIntrinsicsBlockSize,
          held.empty() ? nullptr : new ceres::SubsetManifold(kIntrinsicsBlockSize, held));
      if (opt.fix_aspect_ratio)
        problem.AddResidualBlock(
            AspectRatioResidual::Create(cell.cameras[c].intrinsics.fx_px / cell.cameras[c].intrinsics.fy_px),
            nullptr, (*intrinsics)[c].data());
      if (const auto& s = cell.cameras[c].intrinsics_sigma)
        problem.AddResidualBlock(IntrinsicsPriorResidual::Create(cell.cameras[c].intrinsics, s->focal_px,
                                                                 s->center_px, s->distortion),
                                 nullptr, (*intrinsics)[c].data());
    }
  for (const FrameInfo& f : infos) {
    double* b = (*blocks)[f.name].data();
    problem.AddParameterBlock(b, kPoseBlockSize, new PoseManifold());
    if (f.constant)
      problem.SetParameterBlockConstant(b);
    else if (f.per_snapshot)
      per_snapshot_blocks.insert(b);
  }
  std::vector<std::vector<Eigen::Vector3d>> target_points(cell.targets.size());
  std::vector<std::map<int, int>> point_index(cell.targets.size());
  for (size_t t = 0; t < cell.targets.size(); ++t)
    for (const auto& p : cell.targets[t].geometry.Points()) {
      point_index[t][p.id] = static_cast<int>(target_points[t].size());
      target_points[t].push_back(p.position_m);
    }
  bool& shared_elimination = built.shared_elimination;
  const size_t n = d.observations.size();
  for (size_t i = 0; i < n;) {
    const Observation& first = d.observations[i];
    size_t j = i;
    std::vector<Eigen::Vector3d> pts;
    std::vector<Eigen::Vector2d> uv;
    while (j < n && d.observations[j].snapshot == first.snapshot &&
           d.observations[j].camera == first.camera && d.observations[j].target == first.target) {
      if (!dropped[j]) {
        pts.push_back(target_points[first.target][point_index[first.target].at(d.observations[j].point)]);
        uv.emplace_back(d.observations[j].u_px, d.observations[j].v_px);
      }
      ++j;
    }
    i = j;
    if (pts.empty()) continue;
    const Camera& cam = cell.cameras[first.camera];
    const Target& tgt = cell.targets[first.target];
    std::string cam_mount = MountFrameName(cam.mount, d, first.snapshot);
    std::string tgt_mount = MountFrameName(tgt.mount, d, first.snapshot);
    if (!cam_mount.empty() && cam_mount == tgt_mount)
      cam_mount.clear(), tgt_mount.clear();  // the flange cancels
    std::vector<double*> params;
    if (!cam_mount.empty()) params.push_back(blocks->at(cam_mount).data());
    params.push_back(blocks->at(CameraFrameName(cam.name)).data());
    if (!tgt_mount.empty()) params.push_back(blocks->at(tgt_mount).data());
    params.push_back(blocks->at(TargetFrameName(tgt.name)).data());
    if (opt.refine_intrinsics) params.push_back((*intrinsics)[first.camera].data());
    int e_blocks = 0;
    for (double* p : params) e_blocks += per_snapshot_blocks.count(p);
    shared_elimination = shared_elimination || e_blocks > 1;
    const int cb = cam_mount.empty() ? 1 : 2, tb = tgt_mount.empty() ? 1 : 2;
    if (opt.loss == SolveOptions::Loss::kNone) {
      problem.AddResidualBlock(
          MakeReprojection(cb, tb, opt.refine_intrinsics, cam.intrinsics, cam.pixel_noise_px, pts, uv),
          nullptr, params);
    } else {
      // A robust loss acts on a whole residual block: one block per point, so that one bad corner is
      // down-weighted alone.
      for (size_t k = 0; k < pts.size(); ++k) {
        // Scale in whitened units: pixels over sigma, or (negative value, internal) a multiple of sigma.
        const double s = opt.loss_scale_px > 0 ? opt.loss_scale_px / cam.pixel_noise_px : -opt.loss_scale_px;
        ceres::LossFunction* loss = opt.loss == SolveOptions::Loss::kHuber
                                        ? static_cast<ceres::LossFunction*>(new ceres::HuberLoss(s))
                                        : new ceres::CauchyLoss(s);
        problem.AddResidualBlock(MakeReprojection(cb, tb, opt.refine_intrinsics, cam.intrinsics,
                                                  cam.pixel_noise_px, {pts[k]}, {uv[k]}),
                                 loss, params);
      }
    }
  }
  // Robot pose priors: the controller's report is a measurement with the declared repeatability.
  if (cell.robot.present)
    for (const Snapshot& s : d.snapshots) {
      double* b = blocks->at(FlangeFrameName(s.id)).data();
      if (problem.IsParameterBlockConstant(b)) continue;
      problem.AddResidualBlock(PosePriorResidual::Create(*s.measured_world_from_flange,
                                                         std::max(cell.robot.noise_translation_m, kMinSigma),
                                                         std::max(cell.robot.noise_rotation_rad, kMinSigma)),
                               nullptr, b);
    }
  // Marker offsets from CAD, within the placement tolerance.
  for (const Target& t : cell.targets)
    if (t.prior == OffsetPrior::kPrior &&
        blocks->count(TargetFrameName(t.name)))  // unobserved targets are not estimated
      problem.AddResidualBlock(
          PosePriorResidual::Create(*t.mount_from_target, std::max(t.prior_sigma_translation_m, kMinSigma),
                                    std::max(t.prior_sigma_rotation_rad, kMinSigma)),
          nullptr, blocks->at(TargetFrameName(t.name)).data());

  return built;
}

}  // namespace cellcal
