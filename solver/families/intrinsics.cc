// The intrinsics family: each camera's intrinsics as an unknown when they are refined (an 18-entry block with
// the entries beyond the camera's distortion model and the options' held entries fixed by its manifold), and
// the prior of its declared uncertainty.
#include <ceres/ceres.h>

#include <algorithm>

#include "problems/residuals.h"
#include "solver/families/families.h"

namespace cellcal {
namespace {

const std::vector<std::string> kIntrinsicsRows = {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2",    "k3",
                                                  "k4", "k5", "k6", "s1", "s2", "s3", "s4", "tau_x", "tau_y"};

class Intrinsics : public ResidualFamily {
 public:
  const char* name() const override { return "intrinsics"; }

  void RegisterUnknowns(const CellProblem& cp,
                        const SolveOptions& opt,
                        const std::vector<CameraIntrinsics>& start,
                        ParameterTable* table) const override {
    if (!opt.refine_intrinsics) return;
    for (int c = 0; c < cp.num_cameras(); ++c) {
      const CameraIntrinsics& in = cp.cell().cameras[c].intrinsics;
      // Coefficients beyond the camera's model stay 0.
      std::vector<int> held = opt.held_intrinsics;
      for (int i = 4 + static_cast<int>(in.distortion.size()); i < kIntrinsicsBlockSize; ++i)
        held.push_back(i);
      ParameterBlock b;
      b.kind = kIntrinsicsKind;
      b.owner = c;
      b.label = "intrinsics/" + cp.cell().cameras[c].name;
      b.ambient = kIntrinsicsBlockSize;
      const bool tie = opt.fix_aspect_ratio;
      const double ratio = in.fx_px / in.fy_px;
      b.new_manifold = [held, tie, ratio] { return new IntrinsicsManifold(held, tie, ratio); };
      b.row_names = kIntrinsicsRows;
      // A camera not refined keeps its block, held (the reprojection cost reads its intrinsics from it).
      b.constant = !RefinesIntrinsics(cp, opt, c);
      const IntrinsicsBlock values = ToIntrinsicsBlock(b.constant ? in : start[c]);
      table->Add(std::move(b), std::vector<double>(values.begin(), values.end()));
    }
  }

  void AddResiduals(BuildContext* ctx) const override {
    if (!ctx->options.refine_intrinsics || !ctx->options.intrinsics_prior) return;
    for (int c = 0; c < ctx->problem.num_cameras(); ++c) {
      const Camera& camera = ctx->problem.cell().cameras[c];
      const auto covariance = IntrinsicsCovariance(camera);
      if (!covariance || !RefinesIntrinsics(ctx->problem, ctx->options, c)) continue;
      ceres::CostFunction* cost = IntrinsicsPriorResidual::Create(camera.intrinsics, *covariance);
      // Not a noise group of the cell: the prior's covariance is taken as given.
      ctx->AddResidualBlock(cost, nullptr, {*ctx->values.Find(kIntrinsicsKind, c)},
                            BlockRows::Uniform(cost->num_residuals(), -1, 1.0));
    }
  }
};

}  // namespace

bool RefinesIntrinsics(const CellProblem& cp, const SolveOptions& opt, int camera) {
  if (!opt.refine_intrinsics) return false;
  const std::vector<int>& only = opt.refined_cameras;
  return only.empty() || std::find(only.begin(), only.end(), camera) != only.end() ||
         IntrinsicsCovariance(cp.cell().cameras[camera]).has_value();
}

std::shared_ptr<const ResidualFamily> IntrinsicsFamily() { return std::make_shared<Intrinsics>(); }

}  // namespace cellcal
