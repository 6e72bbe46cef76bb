// Implementation of BuildProblem (see problem_builder.h).
#include "solver/problem_builder.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "problems/reprojection_cost.h"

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

// The points of one view, all with one sigma, share one loss scale in pixels.
bool OneSigma(const std::vector<double>& sigmas) {
  return std::all_of(sigmas.begin(), sigmas.end(), [&](double s) { return s == sigmas.front(); });
}

}  // namespace

int NumNoiseGroups(int num_cameras) { return 2 * num_cameras + 5; }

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

int NoiseGroupIndex(NoiseGroupKind kind, int camera, int num_cameras) {
  switch (kind) {
    case NoiseGroupKind::kCameraPixels:
      return camera;
    case NoiseGroupKind::kCameraStaticScenes:
      return num_cameras + camera;
    case NoiseGroupKind::kRobotRotation:
      return 2 * num_cameras;
    case NoiseGroupKind::kRobotTranslation:
      return 2 * num_cameras + 1;
    case NoiseGroupKind::kRobot:
      return 2 * num_cameras + 2;
    case NoiseGroupKind::kCadRotation:
      return 2 * num_cameras + 3;
    case NoiseGroupKind::kCadTranslation:
      return 2 * num_cameras + 4;
  }
  return 0;
}

namespace {

// One reprojection block's points: positions in the target frame, pixels, their sigmas, and what they stand
// for.
struct ViewPoints {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> pixels;
  std::vector<double> sigmas;
  std::vector<std::vector<int>> observations;
};

// The points of a view, or of a static scene (the mean of each corner's detections over its views).
ViewPoints Gather(const CellProblem& cp,
                  const std::vector<int>& views,
                  const CameraNoise& noise,
                  double w,
                  const std::vector<char>& dropped) {
  const bool static_scene = cp.views()[views.front()].scene >= 0;
  std::map<int, std::vector<int>> by_point;  // point id -> observations
  for (int v : views)
    for (int i = cp.views()[v].first; i < cp.views()[v].end; ++i)
      if (!dropped[i]) by_point[cp.observations()[i].point].push_back(i);
  ViewPoints out;
  for (const auto& [id, obs] : by_point) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int i : obs) mean += Eigen::Vector2d(cp.observations()[i].u_px, cp.observations()[i].v_px);
    out.points.push_back(cp.PointInTarget(obs[0]));
    out.pixels.push_back(mean / static_cast<double>(obs.size()));
    const double variance =
        static_scene ? noise.MeanVariance(static_cast<int>(obs.size()), w) : noise.ViewVariance(w);
    out.sigmas.push_back(std::sqrt(variance));
    out.observations.push_back(obs);
  }
  return out;
}

// Rows of a pose prior with this covariance: rotation and translation rows in their own groups when the
// covariance is diagonal, one group (a factor on the whole covariance) otherwise.
BlockRows PriorRows(const Matrix6d& covariance,
                    NoiseGroupKind rotation,
                    NoiseGroupKind translation,
                    NoiseGroupKind whole,
                    int num_cameras) {
  BlockRows rows;
  const bool diagonal = (covariance - Matrix6d(covariance.diagonal().asDiagonal())).isZero(0);
  for (int i = 0; i < 6; ++i) {
    if (!(covariance(i, i) > 0)) continue;
    rows.group.push_back(
        NoiseGroupIndex(diagonal ? (i < 3 ? rotation : translation) : whole, -1, num_cameras));
    rows.variance.push_back(diagonal ? covariance(i, i) : 1.0);
    rows.oblique.push_back(0.0);
  }
  return rows;
}

}  // namespace

BuiltProblem BuildProblem(const CellProblem& cp,
                          const SolveOptions& opt,
                          const NoiseModel& noise,
                          ParameterValues* values,
                          const std::vector<char>& dropped,
                          BuildPurpose purpose) {
  const Cell& cell = cp.cell();
  const int nc = cp.num_cameras();
  CHECK_EQ(static_cast<int>(values->poses.size()), cp.num_frames());
  CHECK_EQ(static_cast<int>(dropped.size()), cp.num_observations());
  BuiltProblem built;
  built.problem = std::make_unique<ceres::Problem>();
  ceres::Problem& problem = *built.problem;
  std::vector<char> used(cp.num_frames(), 0);  // per frame: in a residual block
  static_assert(sizeof(PoseBlock) == kPoseBlockSize * sizeof(double), "pose blocks are one array");
  const auto first_pose =
      values->poses.empty() ? 0 : reinterpret_cast<std::uintptr_t>(values->poses.front().data());
  auto add_block = [&](ceres::CostFunction* cost, ceres::LossFunction* loss,
                       const std::vector<double*>& params, BlockRows rows) {
    for (const double* p : params) {
      const auto address = reinterpret_cast<std::uintptr_t>(p);
      if (address < first_pose) continue;
      const std::uintptr_t frame = (address - first_pose) / sizeof(PoseBlock);
      if (frame < used.size()) used[frame] = 1;
    }
    built.blocks.push_back(problem.AddResidualBlock(cost, loss, params));
    built.rows.push_back(std::move(rows));
  };
  if (opt.refine_intrinsics)
    for (int c = 0; c < nc; ++c) {
      const CameraIntrinsics& in = cell.cameras[c].intrinsics;
      // Coefficients beyond the camera's model stay 0.
      std::vector<int> held = opt.held_intrinsics;
      for (int i = 4 + static_cast<int>(in.distortion.size()); i < kIntrinsicsBlockSize; ++i)
        held.push_back(i);
      auto* manifold = new IntrinsicsManifold(held, opt.fix_aspect_ratio, in.fx_px / in.fy_px);
      problem.AddParameterBlock(values->intrinsics[c].data(), kIntrinsicsBlockSize, manifold);
      built.intrinsics_manifold.push_back(manifold);
      if (const auto covariance = IntrinsicsCovariance(cell.cameras[c])) {
        ceres::CostFunction* cost = IntrinsicsPriorResidual::Create(in, *covariance);
        BlockRows rows;
        const size_t n = static_cast<size_t>(cost->num_residuals());
        rows.group.assign(n, -1);  // not a noise group of the cell
        rows.variance.assign(n, 1.0);
        rows.oblique.assign(n, 0.0);
        add_block(cost, nullptr, {values->intrinsics[c].data()}, rows);
      }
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
  // The reprojection blocks: one per view, one per static scene seen in several views (its first view stands
  // for the chain, which is the same in all of them).
  std::vector<std::vector<int>> blocks_of_views;
  for (const StaticScene& scene : cp.static_scenes())
    if (scene.views.size() > 1) blocks_of_views.push_back(scene.views);
  for (size_t v = 0; v < cp.views().size(); ++v) {
    const int scene = cp.views()[v].scene;
    if (scene >= 0 && cp.static_scenes()[scene].views.size() > 1) continue;
    blocks_of_views.push_back({static_cast<int>(v)});
  }
  std::sort(blocks_of_views.begin(), blocks_of_views.end());
  const std::vector<Pose> poses = noise.obliquity ? values->Poses() : std::vector<Pose>();
  for (const std::vector<int>& views : blocks_of_views) {
    const TargetView& v = cp.views()[views.front()];
    const int camera = cp.images()[v.image].camera;
    const Camera& cam = cell.cameras[camera];
    // How obliquely the camera sees the target now (the same in every view of a static scene).
    const double w = ViewForeshortening(cp, v, poses, noise);
    ViewPoints vp = Gather(cp, views, noise.cameras[camera], w, dropped);
    if (vp.points.empty()) continue;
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
    const NoiseGroupKind group_kind =
        v.scene >= 0 ? NoiseGroupKind::kCameraStaticScenes : NoiseGroupKind::kCameraPixels;
    auto rows_of = [&](size_t first, size_t count) {
      BlockRows rows;
      for (size_t k = first; k < first + count; ++k) {
        rows.group.insert(rows.group.end(), 2, NoiseGroupIndex(group_kind, camera, nc));
        rows.variance.insert(rows.variance.end(), 2, vp.sigmas[k] * vp.sigmas[k]);
        rows.oblique.insert(rows.oblique.end(), 2, w - 1.0);
        rows.points.push_back(vp.observations[k]);
      }
      return rows;
    };
    const bool reference = opt.formulation == SolveOptions::Formulation::kReference;
    auto cost_of = [&](const std::vector<double>& sigmas, std::vector<Eigen::Vector3d> points,
                       std::vector<Eigen::Vector2d> pixels,
                       std::shared_ptr<const ceres::LossFunction> loss) -> ceres::CostFunction* {
      if (reference)
        return CreateReprojectionCost(camera_blocks, target_blocks, opt.refine_intrinsics, cam.intrinsics,
                                      sigmas, std::move(points), std::move(pixels));
      return new ReprojectionCost(camera_blocks, target_blocks, opt.refine_intrinsics, cam.intrinsics, sigmas,
                                  std::move(points), std::move(pixels), std::move(loss));
    };
    if (opt.loss == SolveOptions::Loss::kNone && !reference) {
      add_block(cost_of(vp.sigmas, vp.points, vp.pixels, nullptr), nullptr, params,
                rows_of(0, vp.points.size()));
      continue;
    }
    // For the solve, a robust loss acts on each point inside the view's block (ReprojectionCost), when the
    // view's points share its scale: the same cost as a block per point.
    if (purpose == BuildPurpose::kSolve && !reference &&
        (opt.loss_scale_unit == SolveOptions::LossScaleUnit::kSigmas || OneSigma(vp.sigmas))) {
      std::shared_ptr<const ceres::LossFunction> loss(NewLoss(opt, vp.sigmas.front()));
      add_block(cost_of(vp.sigmas, vp.points, vp.pixels, loss), nullptr, params,
                rows_of(0, vp.points.size()));
      continue;
    }
    // Otherwise one block per point, so that one bad corner is down-weighted alone by Ceres' loss (whose
    // corrected Jacobian the covariance of a robust fit uses).
    for (size_t k = 0; k < vp.points.size(); ++k)
      add_block(cost_of({vp.sigmas[k]}, {vp.points[k]}, {vp.pixels[k]}, nullptr),
                opt.loss == SolveOptions::Loss::kNone ? nullptr : NewLoss(opt, vp.sigmas[k]), params,
                rows_of(k, 1));
  }
  // Robot pose priors (the controller's report is a measurement with the declared repeatability) and marker
  // offsets from CAD (within the placement tolerance).
  for (int i = 0; i < cp.num_frames(); ++i) {
    const FrameInfo& f = cp.frame(FrameId(i));
    if (built.freedom[i].None()) continue;
    double* b = values->poses[i].data();
    std::optional<Matrix6d> covariance;
    NoiseGroupKind rotation = NoiseGroupKind::kRobotRotation, translation = NoiseGroupKind::kRobotTranslation,
                   whole = NoiseGroupKind::kRobot;
    if (f.kind == FrameKind::kFlange) covariance = noise.robot_covariance;
    if (f.kind == FrameKind::kTarget && cell.targets[f.target].prior == OffsetPrior::kPrior) {
      covariance = noise.CadCovariance(cell.targets[f.target]);
      rotation = NoiseGroupKind::kCadRotation, translation = NoiseGroupKind::kCadTranslation;
      whole = NoiseGroupKind::kCadTranslation;  // CAD tolerances are always per axis
    }
    if (!covariance) continue;
    BlockRows rows = PriorRows(*covariance, rotation, translation, whole, nc);
    add_block(PosePriorResidual::Create(*f.given, WhiteningOf(*covariance)), nullptr, {b}, rows);
  }
  // (Ceres' own GetResidualBlocksForParameterBlock scans every residual block per call.)
  built.frame_in_problem.assign(cp.num_frames(), false);
  for (int i = 0; i < cp.num_frames(); ++i)
    built.frame_in_problem[i] = used[i] && !problem.IsParameterBlockConstant(values->poses[i].data());
  return built;
}

}  // namespace cellcal
