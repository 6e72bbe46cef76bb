// The reprojection family: every detected point of every target view, r = (project(camera_from_target * p) -
// uv) / sigma, one residual block per view on the pose blocks of its camera and target chains (and the
// camera's intrinsics when refined). A static scene seen in several views (a fixed camera, a static target)
// enters once, as one residual per corner on the mean of its detections with the variance of that mean
// (MODEL.md: repeated views count once). Its rows belong to the camera's pixel group, or its static-scene
// group. A view of a moving board by a camera with a clock offset has that block after its chain's, then a
// view with its own error modelled (the view-effect family) that block.
#include <ceres/ceres.h>

#include <algorithm>
#include <optional>

#include "problems/reprojection_cost.h"
#include "solver/clock_offsets.h"
#include "solver/families/families.h"

namespace cellcal {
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
  // (point id, observation) in the order the views list them, then by point id (stable: a point's
  // observations in that order), each point's run of observations one point of the block.
  std::vector<std::pair<int, int>> by_point;
  for (int v : views)
    for (int i = cp.views()[v].first; i < cp.views()[v].end; ++i)
      if (!dropped[i]) by_point.emplace_back(cp.observations()[i].point, i);
  std::stable_sort(by_point.begin(), by_point.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  ViewPoints out;
  out.points.reserve(by_point.size()), out.pixels.reserve(by_point.size());
  out.sigmas.reserve(by_point.size()), out.observations.reserve(by_point.size());
  for (size_t first = 0, end = 0; first < by_point.size(); first = end) {
    for (end = first; end < by_point.size() && by_point[end].first == by_point[first].first;) ++end;
    std::vector<int> obs;
    obs.reserve(end - first);
    for (size_t k = first; k < end; ++k) obs.push_back(by_point[k].second);
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int i : obs) mean += Eigen::Vector2d(cp.observations()[i].u_px, cp.observations()[i].v_px);
    out.points.push_back(cp.PointInTarget(obs[0]));
    out.pixels.push_back(mean / static_cast<double>(obs.size()));
    const double variance =
        static_scene ? noise.MeanVariance(static_cast<int>(obs.size()), w) : noise.ViewVariance(w);
    out.sigmas.push_back(std::sqrt(variance));
    out.observations.push_back(std::move(obs));
  }
  return out;
}

// The views each block stands for: one per view, one per static scene seen in several views (its first view
// stands for the chain, which is the same in all of them).
std::vector<std::vector<int>> BlocksOfViews(const CellProblem& cp) {
  std::vector<std::vector<int>> out;
  for (const StaticScene& scene : cp.static_scenes())
    if (scene.views.size() > 1) out.push_back(scene.views);
  for (size_t v = 0; v < cp.views().size(); ++v) {
    const int scene = cp.views()[v].scene;
    if (scene >= 0 && cp.static_scenes()[scene].views.size() > 1) continue;
    out.push_back({static_cast<int>(v)});
  }
  std::sort(out.begin(), out.end());
  return out;
}

class Reprojection : public ResidualFamily {
 public:
  const char* name() const override { return "reprojection"; }

  void RegisterNoiseGroups(const CellProblem& cp, const SolveOptions&, NoiseGroups* groups) const override {
    for (int c = 0; c < cp.num_cameras(); ++c) {
      groups->Add(CameraPixelsGroup(cp.cell(), c));
      groups->Add(CameraStaticScenesGroup(cp.cell(), c));
    }
  }

  void AddResiduals(BuildContext* ctx) const override {
    const std::optional<ClockModel> clock = ClockModelOf(ctx->problem, ctx->options);
    const std::vector<Pose> poses = ctx->noise.obliquity || clock ? ctx->values.Poses() : std::vector<Pose>();
    for (const std::vector<int>& views : BlocksOfViews(ctx->problem))
      AddView(ctx, views, poses, clock ? &*clock : nullptr);
  }

 private:
  // The block (or, under a robust loss that needs it, the blocks) of one view or static scene.
  void AddView(BuildContext* ctx,
               const std::vector<int>& views,
               const std::vector<Pose>& poses,
               const ClockModel* clock) const {
    const CellProblem& cp = ctx->problem;
    const SolveOptions& opt = ctx->options;
    const TargetView& v = cp.views()[views.front()];
    const int camera = cp.images()[v.image].camera;
    // How obliquely the camera sees the target now (the same in every view of a static scene).
    const double w = ViewForeshortening(cp, v, poses, ctx->noise);
    ViewPoints vp = Gather(cp, views, ctx->noise.cameras[camera], w, ctx->dropped);
    if (vp.points.empty()) return;
    // A mount both sides share (the flange of one snapshot) cancels out.
    const bool cancels = v.SharesMount();
    std::vector<int> blocks;
    if (!cancels && !v.camera_chain.mount.IsWorld())
      blocks.push_back(ctx->values.PoseIndex(v.camera_chain.mount));
    blocks.push_back(ctx->values.PoseIndex(v.camera_chain.frame));
    if (!cancels && !v.target_chain.mount.IsWorld())
      blocks.push_back(ctx->values.PoseIndex(v.target_chain.mount));
    blocks.push_back(ctx->values.PoseIndex(v.target_chain.frame));
    // The camera's clock offset, where the view's target moves and its motion is known at the snapshot.
    const auto clock_block =
        clock && clock->view[views.front()] ? ctx->values.Find(kClockOffsetKind, camera) : std::nullopt;
    const auto twist = clock_block ? TargetTwist(cp, *clock, poses, views.front()) : std::nullopt;
    if (twist) blocks.push_back(*clock_block);
    // The view's own error, where it is modelled (a view of its own, never a static scene).
    const auto effect = views.size() == 1 ? ctx->values.Find(kViewEffectKind, views.front()) : std::nullopt;
    if (effect) blocks.push_back(*effect);
    const Eigen::Vector3d centre = ViewCentre(cp, v);
    if (opt.refine_intrinsics) blocks.push_back(*ctx->values.Find(kIntrinsicsKind, camera));
    const int camera_blocks = (cancels || v.camera_chain.mount.IsWorld()) ? 1 : 2;
    const int target_blocks = (cancels || v.target_chain.mount.IsWorld()) ? 1 : 2;
    const int group = *ctx->groups().Find(
        v.scene >= 0 ? NoiseGroupKind::kCameraStaticScenes : NoiseGroupKind::kCameraPixels, camera);
    auto rows_of = [&](size_t first, size_t count) {
      BlockRows rows;
      rows.group.reserve(2 * count), rows.variance.reserve(2 * count), rows.oblique.reserve(2 * count);
      rows.points.reserve(count);
      for (size_t k = first; k < first + count; ++k) {
        rows.group.insert(rows.group.end(), 2, group);
        rows.variance.insert(rows.variance.end(), 2, vp.sigmas[k] * vp.sigmas[k]);
        rows.oblique.insert(rows.oblique.end(), 2, w - 1.0);
        rows.points.push_back(vp.observations[k]);
      }
      return rows;
    };
    const CameraIntrinsics& intrinsics = cp.cell().cameras[camera].intrinsics;
    const bool reference = opt.formulation == SolveOptions::Formulation::kReference;
    auto cost_of = [&](const std::vector<double>& sigmas, std::vector<Eigen::Vector3d> points,
                       std::vector<Eigen::Vector2d> pixels,
                       std::shared_ptr<const ceres::LossFunction> loss) -> ceres::CostFunction* {
      if (reference)
        return CreateReprojectionCost(camera_blocks, target_blocks, opt.refine_intrinsics, intrinsics, sigmas,
                                      std::move(points), std::move(pixels));
      return new ReprojectionCost(camera_blocks, target_blocks, opt.refine_intrinsics, intrinsics, sigmas,
                                  std::move(points), std::move(pixels), std::move(loss),
                                  effect ? &centre : nullptr, twist ? &*twist : nullptr,
                                  opt.rolling_shutter != SolveOptions::RollingShutter::kOff);
    };
    if (opt.loss == SolveOptions::Loss::kNone && !reference) {
      BlockRows rows = rows_of(0, vp.points.size());
      ctx->AddResidualBlock(cost_of(vp.sigmas, std::move(vp.points), std::move(vp.pixels), nullptr), nullptr,
                            blocks, std::move(rows));
      return;
    }
    // For the solve, a robust loss acts on each point inside the view's block (ReprojectionCost), when the
    // view's points share its scale: the same cost as a block per point.
    if (ctx->purpose == BuildPurpose::kSolve && !reference &&
        (opt.loss_scale_unit == SolveOptions::LossScaleUnit::kSigmas || OneSigma(vp.sigmas))) {
      std::shared_ptr<const ceres::LossFunction> loss(NewLoss(opt, vp.sigmas.front()));
      BlockRows rows = rows_of(0, vp.points.size());
      ctx->AddResidualBlock(cost_of(vp.sigmas, std::move(vp.points), std::move(vp.pixels), loss), nullptr,
                            blocks, std::move(rows));
      return;
    }
    // Otherwise one block per point, so that one bad corner is down-weighted alone by Ceres' loss (whose
    // corrected Jacobian the covariance of a robust fit uses).
    for (size_t k = 0; k < vp.points.size(); ++k)
      ctx->AddResidualBlock(cost_of({vp.sigmas[k]}, {vp.points[k]}, {vp.pixels[k]}, nullptr),
                            opt.loss == SolveOptions::Loss::kNone ? nullptr : NewLoss(opt, vp.sigmas[k]),
                            blocks, rows_of(k, 1));
  }
};

}  // namespace

std::shared_ptr<const ResidualFamily> ReprojectionFamily() { return std::make_shared<Reprojection>(); }

}  // namespace cellcal
