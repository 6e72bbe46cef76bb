// Implementation of the target scale check (see target_scale.h).
#include "solver/target_scale.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>

#include "solver/normal_equations.h"
#include "solver/problem_builder.h"
#include "solver/solve_once.h"

namespace cellcal {
namespace {

// The cell re-solved with every target `scale` times its declared size, from the solution.
struct Refit {
  double cost = 0;
  std::vector<Pose> poses;
  bool usable = false;
};

class Profile {
 public:
  Profile(const SolveResult& r, int threads) : r_(r) {
    options_ = r.options;
    // The solve's own cost: its loss, the dropped points left out (a robust loss that keeps outliers in,
    // --outlier_sigma=0, keeps them from deciding the scale).
    options_.progress = false;
    options_.threads = threads;
  }
  const Refit& At(double scale) {
    const auto key = static_cast<long>(std::lround(scale * 1e9));
    auto it = cache_.find(key);
    if (it != cache_.end()) return it->second;
    const auto problem = CellProblem::Make(WithTargetsScaled(r_.problem->dataset(), scale));
    ParameterTable values = RegisterUnknowns(*problem, options_, r_.poses, r_.intrinsics, &r_.parameters);
    const Round round = SolveOnce(*problem, options_, r_.noise, &values, r_.dropped, kTrialSolve);
    Refit f;
    f.usable = round.summary.IsSolutionUsable();
    f.cost = round.summary.final_cost;
    f.poses = values.Poses();
    ++solves_;
    return cache_.emplace(key, std::move(f)).first->second;
  }
  int solves() const { return solves_; }

 private:
  const SolveResult& r_;
  SolveOptions options_;
  std::map<long, Refit> cache_;
  int solves_ = 0;
};

// Every static frame's shift from the declared size to the preferred one (`shift(i)` for frame i), in its
// sigmas, largest first.
template <typename Shift>
std::vector<FrameShift> StaticShifts(const SolveResult& r, const CovarianceReport& cov, const Shift& shift) {
  std::vector<FrameShift> out;
  for (int i = 0; i < r.problem->num_frames(); ++i) {
    const FrameInfo& f = r.problem->frames()[i];
    const BlockCovariance* b = cov.Find(FrameId(i));
    if (f.per_snapshot() || f.constant || !b) continue;
    out.push_back(ShiftInSigmas(f.name, shift(i), b->covariance));
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const FrameShift& x, const FrameShift& y) { return x.sigmas > y.sigmas; });
  return out;
}

// The profile linearised at the solution: the cell with the print scale as one more unknown, one
// Gauss-Newton step from s = 1. The residuals' derivative in s, J_s, by central differences of two
// evaluations at the solved poses; the other unknowns re-estimated along it through the normal equations:
// cost(1 + d) = cost(1) + d J_s^T r + d^2 a / 2, a = |R J_s|^2 = J_s^T J_s - b^T (J^T J)^-1 b, b = J^T J_s.
struct Linearised {
  double scale = 1;
  double curvature = 0;                  // a = cost'' (cost = chi-square / 2)
  std::vector<Vector6d> per_unit_scale;  // per frame of the problem
};

std::optional<Linearised> Linearise(const SolveResult& r, int threads, double h) {
  if (r.options.loss != SolveOptions::Loss::kNone) return std::nullopt;
  const CellProblem& cp = *r.problem;
  SolveOptions plain = r.options;
  plain.progress = false;
  plain.threads = threads;
  ParameterTable values = RegisterUnknowns(cp, plain, r.poses, r.intrinsics, &r.parameters);
  BuiltProblem built = BuildProblem(cp, plain, r.noise, &values, r.dropped);
  const NormalEquations normal(cp, &built, &values, plain.eigen_threshold, threads);
  if (!normal.observable()) return std::nullopt;
  const std::vector<double>& residuals = normal.residuals();
  // The same rows (the same blocks in the same order) with every target s times its declared size.
  auto residuals_at = [&](double s) -> std::optional<std::vector<double>> {
    const auto scaled = CellProblem::Make(WithTargetsScaled(cp.dataset(), s));
    ParameterTable v = RegisterUnknowns(*scaled, plain, r.poses, r.intrinsics, &r.parameters);
    BuiltProblem b = BuildProblem(*scaled, plain, r.noise, &v, r.dropped);
    ceres::Problem::EvaluateOptions eval;
    eval.residual_blocks = b.blocks;
    eval.apply_loss_function = false;
    eval.num_threads = std::max(1, threads);
    std::vector<double> out;
    if (!b.problem->Evaluate(eval, nullptr, &out, nullptr, nullptr) || out.size() != residuals.size())
      return std::nullopt;
    return out;
  };
  const auto above = residuals_at(1.0 + h), below = residuals_at(1.0 - h);
  if (!above || !below) return std::nullopt;
  const ceres::CRSMatrix& jac = normal.jacobian();
  Eigen::VectorXd js(residuals.size()), b = Eigen::VectorXd::Zero(jac.num_cols);
  double g = 0;
  for (size_t i = 0; i < residuals.size(); ++i) {
    js[i] = ((*above)[i] - (*below)[i]) / (2.0 * h);
    g += js[i] * residuals[i];
    for (int k = jac.rows[i]; k < jac.rows[i + 1]; ++k) b[jac.cols[k]] += jac.values[k] * js[i];
  }
  const Eigen::VectorXd step = normal.Step(b);  // the unknowns' change per unit of scale
  Linearised out;
  out.curvature = js.squaredNorm() + b.dot(step);
  if (!(out.curvature > 0)) return std::nullopt;
  out.scale = 1.0 - g / out.curvature;
  out.per_unit_scale.assign(cp.num_frames(), Vector6d::Zero());
  for (const auto& [frame, change] : normal.PoseChanges(step)) out.per_unit_scale[frame.index()] = change;
  return out;
}

// The linearised profile as the check's answer, where its scale lies within opt.linear_max_z of its sigmas
// from 1 (false: the re-solved profile decides).
bool LinearisedAnswer(const SolveResult& r,
                      const CovarianceReport& cov,
                      const TargetScaleOptions& opt,
                      TargetScale* out) {
  if (!(opt.linear_max_z > 0)) return false;
  const auto lin = Linearise(r, opt.threads, opt.linear_step);
  if (!lin) return false;
  const double sigma = std::max(1.0, r.sigma0) / std::sqrt(lin->curvature);
  const double z = (lin->scale - 1.0) / sigma;
  if (sigma > 0.2 || std::abs(z) > opt.linear_max_z) return false;
  out->determined = true, out->linearised = true;
  out->scale = lin->scale, out->sigma = sigma, out->z = z;
  out->per_unit_scale = lin->per_unit_scale;
  out->frames =
      StaticShifts(r, cov, [&](int i) { return Vector6d(lin->per_unit_scale[i] * (lin->scale - 1.0)); });
  return true;
}

}  // namespace

Dataset WithTargetsScaled(Dataset d, double s) {
  for (Target& t : d.cell.targets) {
    TargetGeometry& g = t.geometry;
    g.marker_side_m *= s, g.square_m *= s, g.separation_m *= s;
    for (TargetPoint& p : g.points) p.position_m *= s;
  }
  return d;
}

TargetScale CheckTargetScale(const SolveResult& r,
                             const CovarianceReport& cov,
                             const TargetScaleOptions& opt) {
  TargetScale out;
  if (!r.problem || !r.usable || !cov.observable) {
    out.note = "not checked: no solution with a covariance";
    return out;
  }
  if (!r.problem->cell().robot.present) {
    out.note = "not checked: without a robot the targets' sizes are the cell's only scale";
    return out;
  }
  const int snapshots = r.problem->num_snapshots();
  if (!opt.always && snapshots > opt.max_snapshots) {
    out.note = "not checked: " + std::to_string(snapshots) + " snapshots (more than " +
               std::to_string(opt.max_snapshots) + ")";
    return out;
  }
  out.run = true;
  if (LinearisedAnswer(r, cov, opt, &out)) return out;
  Profile profile(r, opt.threads);
  const double h = opt.step;
  // A parabola through three re-solves around the centre, moved to its minimum until that lies within the
  // step (a print several percent off needs two or three moves).
  double centre = 1.0, a = 0, best = 1.0;
  const Refit* ends[2] = {nullptr, nullptr};  // the last re-solves at centre -+ h
  for (int move = 0; move < 5; ++move) {
    const Refit &lo = profile.At(centre - h), &mid = profile.At(centre), &hi = profile.At(centre + h);
    if (!lo.usable || !mid.usable || !hi.usable) {
      char text[96];
      std::snprintf(text, sizeof text, "not checked: the re-solves around s = %.4f did not converge", centre);
      out.note = text;
      out.solves = profile.solves();
      return out;
    }
    a = (hi.cost + lo.cost - 2.0 * mid.cost) / (2.0 * h * h);
    ends[0] = &lo, ends[1] = &hi;
    if (!(a > 0)) break;
    best = centre - (hi.cost - lo.cost) / (2.0 * h) / (2.0 * a);
    if (std::abs(best - centre) <= h) break;
    centre = std::clamp(best, centre - 0.1, centre + 0.1);
  }
  out.solves = profile.solves();
  // Cost = chi-square / 2: one sigma where it rises by 1/2.
  const double sigma = a > 0 ? std::max(1.0, r.sigma0) / std::sqrt(2.0 * a) : 0.0;
  if (!(a > 0) || sigma > 0.2 || std::abs(best - 1.0) > 0.5) {
    out.note =
        "the data do not determine the targets' scale (the robot's translations are too small or "
        "absent from the views)";
    return out;
  }
  out.determined = true;
  out.scale = best, out.sigma = sigma, out.z = (best - 1.0) / sigma;
  out.rejected = std::abs(out.z) > kScaleRejectZ;
  const Refit &declared = profile.At(1.0), &preferred = profile.At(best);
  out.solves = profile.solves();
  if (preferred.usable)
    out.frames =
        StaticShifts(r, cov, [&](int i) { return TangentError(declared.poses[i], preferred.poses[i]); });
  for (int i = 0; i < r.problem->num_frames(); ++i)
    out.per_unit_scale.push_back(TangentError(ends[0]->poses[i], ends[1]->poses[i]) / (2.0 * h));
  return out;
}

}  // namespace cellcal
