// The view-effect family (SolveOptions::view_effect): for the cameras whose views of a moving target share
// an error (residual_structure.h), each such view gets a perturbation of the target's pose as that camera
// sees it, about its points' centroid in its own axes, a 7-value pose block eliminated with its snapshot; the
// reprojection family composes it into the view's chain. Its prior, identity with a 1-sigma per axis of
// rotation (rad) and translation (m), is two noise groups per camera whose factors the variance components
// learn: the view's shared error then counts once, not once per corner.
#include "problems/residuals.h"
#include "solver/families/families.h"
#include "solver/residual_structure.h"

namespace cellcal {
namespace {

const std::vector<std::string> kEffectRows = {"rx", "ry", "rz", "tx", "ty", "tz"};

const SolveOptions::ViewEffectCamera* EffectOf(const SolveOptions& opt, int camera) {
  for (const SolveOptions::ViewEffectCamera& v : opt.view_effects)
    if (v.camera == camera) return &v;
  return nullptr;
}

class ViewEffect : public ResidualFamily {
 public:
  const char* name() const override { return "view effect"; }

  void RegisterUnknowns(const CellProblem& cp,
                        const SolveOptions& opt,
                        const std::vector<CameraIntrinsics>&,
                        ParameterTable* table) const override {
    if (opt.view_effects.empty()) return;
    for (int v : SharedErrorViews(cp)) {
      const TargetView& view = cp.views()[v];
      const Image& image = cp.images()[view.image];
      if (!EffectOf(opt, image.camera)) continue;
      ParameterBlock b;
      b.kind = kViewEffectKind;
      b.owner = v;
      b.label = "view/" + cp.cell().cameras[image.camera].name + "@" +
                std::to_string(cp.dataset().snapshots[image.snapshot].id) + "/" +
                cp.cell().targets[view.target].name;
      b.ambient = kPoseBlockSize;
      b.snapshot = image.snapshot;
      b.new_manifold = [] { return NewPoseManifold(PoseFreedom{}); };
      b.row_names = kEffectRows;
      const PoseBlock identity = ToBlock(Pose::Identity());
      table->Add(std::move(b), std::vector<double>(identity.begin(), identity.end()));
    }
  }

  void RegisterNoiseGroups(const CellProblem& cp,
                           const SolveOptions& opt,
                           NoiseGroups* groups) const override {
    for (const SolveOptions::ViewEffectCamera& v : opt.view_effects) {
      if (v.camera >= cp.num_cameras()) continue;
      groups->Add(FactorGroup(ViewRotationGroupName(cp.cell(), v.camera), "deg", RadToDeg(v.rotation_rad)));
      groups->Add(FactorGroup(ViewTranslationGroupName(cp.cell(), v.camera), "mm", v.translation_m * 1e3));
    }
  }

  void AddResiduals(BuildContext* ctx) const override {
    const CellProblem& cp = ctx->problem;
    for (const SolveOptions::ViewEffectCamera& v : ctx->options.view_effects) {
      if (v.camera >= cp.num_cameras()) continue;
      const std::string rotation_name = ViewRotationGroupName(cp.cell(), v.camera),
                        translation_name = ViewTranslationGroupName(cp.cell(), v.camera);
      const int rotation = *ctx->groups().Find(rotation_name),
                translation = *ctx->groups().Find(translation_name);
      Matrix6d covariance = Matrix6d::Zero();
      covariance.diagonal().head<3>().setConstant(v.rotation_rad * v.rotation_rad *
                                                  ctx->noise.Factor(rotation_name));
      covariance.diagonal().tail<3>().setConstant(v.translation_m * v.translation_m *
                                                  ctx->noise.Factor(translation_name));
      BlockRows rows;
      for (int i = 0; i < 6; ++i) {
        rows.group.push_back(i < 3 ? rotation : translation);
        rows.variance.push_back(1.0);  // factor groups: the factor is on the declared variance
        rows.oblique.push_back(0.0);
      }
      for (int view : SharedErrorViews(cp)) {
        if (cp.images()[cp.views()[view].image].camera != v.camera) continue;
        const auto block = ctx->values.Find(kViewEffectKind, view);
        if (!block || ctx->Constant(*block)) continue;
        ctx->AddResidualBlock(PosePriorResidual::Create(Pose::Identity(), WhiteningOf(covariance)), nullptr,
                              {*block}, rows);
      }
    }
  }
};

}  // namespace

std::string ViewRotationGroupName(const Cell& cell, int camera) {
  return "camera/" + cell.cameras[camera].name + " view rotation";
}

std::string ViewTranslationGroupName(const Cell& cell, int camera) {
  return "camera/" + cell.cameras[camera].name + " view translation";
}

std::shared_ptr<const ResidualFamily> ViewEffectFamily() { return std::make_shared<ViewEffect>(); }

}  // namespace cellcal
