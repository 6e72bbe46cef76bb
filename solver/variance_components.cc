// Implementation of one step of variance-component estimation (see variance_components.h): the residuals'
// sums per group, the estimates' own variances, then each group's step by its model (a camera's two-part
// Fisher scoring, or a factor on the declared variances).
#include "solver/variance_components.h"

#include <glog/logging.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <optional>

namespace cellcal {
namespace {

struct GroupSums {
  // Camera groups have two components, the base (d v / d theta_a = 1) and the oblique part (d v / d theta_b =
  // w - 1). With v a row's current variance: the score sum (e~^2 - r) d_k / v and the information
  // sum r d_k d_l / v^2 of Fisher scoring.
  Eigen::Vector2d score = Eigen::Vector2d::Zero();
  Eigen::Matrix2d information = Eigen::Matrix2d::Zero();
  double e2_white = 0;  // sum of whitened e^2
  double r = 0;         // sum of r
  long rows = 0;
};

// What every group's step reads.
struct StepInput {
  const std::vector<GroupSums>& sums;
  const std::optional<Eigen::MatrixXd>& exact;  // Helmert's matrix, where affordable
  const std::vector<double>& factor_variance;   // per group: the variance of its factor's estimate
  const NoiseModel& declared;
  const VarianceOptions& options;
  const VarianceStepOptions& step;
  bool held(int group) const { return group < static_cast<int>(step.held.size()) && step.held[group]; }
};

// The sums of every group's rows; `row_group` receives each residual row's group.
std::vector<GroupSums> SumGroups(const BuiltProblem& built,
                                 const NormalEquations& normal,
                                 std::vector<int>* row_group) {
  std::vector<GroupSums> sums(built.groups.size());
  const std::vector<double>& redundancy = normal.Redundancy();
  const std::vector<double>& residuals = normal.residuals();
  row_group->assign(residuals.size(), -1);
  for (size_t b = 0; b < built.rows.size(); ++b) {
    const BlockRows& rows = built.rows[b];
    const int first = normal.block_rows()[b];
    for (size_t k = 0; k < rows.group.size(); ++k) {
      (*row_group)[first + k] = rows.group[k];
      if (rows.group[k] < 0) continue;
      const double e_white = residuals[first + k], r = std::max(0.0, redundancy[first + k]),
                   v = rows.variance[k];
      const Eigen::Vector2d d(1.0, rows.oblique[k]);
      GroupSums& g = sums[rows.group[k]];
      g.score += (e_white * e_white - r) / v * d;
      g.information += r / (v * v) * d * d.transpose();
      g.e2_white += e_white * e_white;
      g.r += r;
      ++g.rows;
    }
  }
  return sums;
}

// The estimates' own covariance: 2 H^-1 over the estimable groups (Koch), H the Helmert matrix; without it
// only its diagonal part, 2 / sum(r), which ignores how groups trade off (a lower bound). Per group, the
// variance of its factor (0 where not estimable).
std::vector<double> FactorVariances(const std::vector<GroupSums>& sums,
                                    const std::optional<Eigen::MatrixXd>& exact,
                                    double min_redundancy) {
  std::vector<int> estimable;
  for (size_t k = 0; k < sums.size(); ++k)
    if (sums[k].r >= min_redundancy) estimable.push_back(static_cast<int>(k));
  std::vector<double> factor_variance(sums.size(), 0.0);
  for (int k : estimable) factor_variance[k] = 2.0 / sums[k].r;
  if (!exact) return factor_variance;
  Eigen::MatrixXd h(estimable.size(), estimable.size());
  for (size_t a = 0; a < estimable.size(); ++a)
    for (size_t b = 0; b < estimable.size(); ++b) h(a, b) = (*exact)(estimable[a], estimable[b]);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(h);
  if (ldlt.info() == Eigen::Success && ldlt.isPositive()) {
    const Eigen::MatrixXd cov = 2.0 * ldlt.solve(Eigen::MatrixXd::Identity(h.rows(), h.cols()));
    for (size_t a = 0; a < estimable.size(); ++a) factor_variance[estimable[a]] = std::max(0.0, cov(a, a));
  }
  return factor_variance;
}

// The parts of the estimate every model fills the same way, and the step's change.
void Finish(const StepInput& in,
            int group,
            const GroupSums& g,
            double change,
            NoiseGroupEstimate e,
            VarianceStep* out) {
  e.group = group;
  e.redundancy = g.r;
  e.residuals = g.rows;
  e.estimable = g.r >= in.options.min_redundancy;
  // sigma is proportional to the square root of its factor: d sigma / sigma = d factor / 2.
  e.estimated_sigma = e.estimable ? e.estimated * std::sqrt(in.factor_variance[group]) / 2.0 : 0.0;
  out->max_change = std::max(out->max_change, change);
  if (!in.held(group) && in.factor_variance[group] > 0)
    out->max_change_in_sigmas =
        std::max(out->max_change_in_sigmas, change / std::sqrt(in.factor_variance[group]));
  out->estimates.push_back(e);
}

// One Fisher-scoring step on (theta_a, theta_b), theta the variances of the base and the oblique part, exact
// when every w_i and n_i is 1 (theta_a = sum e^2 / sum r); the oblique part only where the views' angles
// differ enough to tell it from the base, it is significant and `oblique_allowed`, never below 0. Returns the
// new (theta_a, theta_b).
Eigen::Vector2d CameraScoring(const GroupSums& g,
                              const Eigen::Vector2d& theta,
                              bool obliquity,
                              bool oblique_allowed) {
  Eigen::Vector2d next = theta;
  const double det = g.information.determinant();
  const bool two =
      obliquity && g.information(1, 1) > 0 && det > 1e-6 * g.information(0, 0) * g.information(1, 1);
  // The oblique part is kept only where the data tell it from the base: above twice its own standard
  // deviation, sqrt(2 (H^-1)_bb); a group of few points, or of points seen alike, has one component.
  bool oblique_significant = false;
  if (two && oblique_allowed) {
    const Eigen::Matrix2d inverse = g.information.inverse();
    next = theta + inverse * g.score;
    oblique_significant = next[1] > 2.0 * std::sqrt(std::max(0.0, 2.0 * inverse(1, 1)));
  }
  if (!two || !oblique_significant) {
    next[1] = two ? 0.0 : theta[1];
    next[0] = theta[0] + (g.score[0] - g.information(0, 1) * (next[1] - theta[1])) / g.information(0, 0);
  }
  next[0] = std::max(next[0], 1e-12);
  return next;
}

// A camera group: views of their own, v_i = theta_a + theta_b (w_i - 1); static scenes the same plus
// frame^2 / n_i, theta the persistent parts. w_i = 1 / cos^2 of the view angle.
void CameraStep(
    const StepInput& in, int index, const NoiseGroup& group, NoiseModel* noise, VarianceStep* out) {
  const GroupSums& g = in.sums[index];
  CameraNoise& n = noise->cameras[group.camera];
  const bool scenes = group.kind == NoiseGroupKind::kCameraStaticScenes;
  NoiseGroupEstimate e;
  e.kind = group.kind;
  e.camera = group.camera;
  e.name = group.name;
  e.unit = group.unit;
  e.declared = group.declared_sigma(in.declared);
  e.undeclared = in.declared.cameras[group.camera].undeclared;
  e.frame_px = scenes ? n.frame_px : 0.0;
  double& base_px = scenes ? n.static_persistent_px.emplace(n.persistent_px()) : n.image_px;
  double& oblique_px = scenes ? n.static_oblique_px : n.oblique_px;
  double change = 0;
  if (g.r >= in.options.min_redundancy && g.information(0, 0) > 0) {
    const Eigen::Vector2d theta(base_px * base_px, oblique_px * oblique_px);
    // A part near the significance threshold can be significant when absent and not when present (the
    // weights change with it), and the steps would alternate between the two for ever (large_cell at 200
    // snapshots: 0.469 and 0.495 px to the 20-step cap): once left out, it stays out.
    const bool allowed = in.step.without_oblique.count(group.name) == 0;
    Eigen::Vector2d next = CameraScoring(g, theta, noise->obliquity, allowed);
    if (allowed && theta[1] > 0 && next[1] == 0) out->oblique_dropped.push_back(group.name);
    e.estimated = std::sqrt(next[0]);
    e.oblique_px = std::sqrt(next[1]);
    if (in.held(index)) next = Eigen::Vector2d(e.declared * e.declared, 0.0);
    change = std::max(std::abs(next[0] / std::max(theta[0], 1e-12) - 1.0),
                      std::abs(next[1] - theta[1]) / std::max(next[0], 1e-12));
    base_px = std::sqrt(next[0]);
    oblique_px = std::sqrt(next[1]);
  } else {
    e.estimated = base_px;
    e.oblique_px = oblique_px;
  }
  e.used = base_px;
  e.agrees_with_declared = in.held(index);
  Finish(in, index, g, change, e, out);
}

// A factor group: s^2 = sum(whitened e^2) / sum(r) on the group's declared variances (their correlations
// kept: only the scale is estimated).
void FactorStep(
    const StepInput& in, int index, const NoiseGroup& group, NoiseModel* noise, VarianceStep* out) {
  const GroupSums& g = in.sums[index];
  const bool estimable = g.r >= in.options.min_redundancy;
  NoiseGroupEstimate e;
  e.kind = group.kind;
  e.name = group.name;
  e.unit = group.unit;
  // The group's current scale on its declared variances, and the scale the data propose.
  const double current = group.factor(*noise, in.declared);
  const double f2 = estimable ? g.e2_white / g.r : 1.0;
  // Fisher scoring on the factor: the score sum(e~^2 - r) / f over the exact information H_kk / f^2 where
  // it is known, else the fixed point f sum(e~^2) / sum(r). Both stop where sum(e~^2) = sum(r); scoring
  // moves in the same direction, further (H_kk <= sum(r)), at most max_step_down in one step.
  double proposed = current * f2;
  if (in.exact && estimable) {
    const double h = (*in.exact)(index, index);
    if (h > 0) {
      const double scored = current * (1.0 + (g.e2_white - g.r) / h);
      proposed = std::isfinite(scored) ? std::max(scored, in.options.max_step_down * current) : proposed;
    }
  }
  e.agrees_with_declared = in.held(index);
  // A group declared far too precise has almost no redundancy (the fit obeys it), so it could never be
  // estimated and would stay overconfident. Where its few residuals are still significantly too large
  // (beyond the 97.5 % point of one degree of freedom), it is loosened, at most max_loosening in variance
  // per step, until it has the redundancy to be estimated. Never tightened on so little.
  const bool loosen = !estimable && g.r >= in.options.min_redundancy_to_loosen &&
                      g.e2_white / g.r > ChiSquareQuantile(0.975, 1.0) && !e.agrees_with_declared;
  if (loosen) proposed = current * std::min(g.e2_white / g.r, in.options.max_loosening);
  // Too little redundancy to estimate: the declared value (not wherever the iterations left it).
  const double next = e.agrees_with_declared ? 1.0 : estimable || loosen ? proposed : 1.0;
  group.apply(next, in.declared, noise);
  e.declared = group.declared_sigma(in.declared);
  e.estimated = e.declared * std::sqrt(estimable ? proposed : current);
  e.used = e.declared * std::sqrt(next);
  Finish(in, index, g, std::abs(next / current - 1.0), e, out);
}

}  // namespace

VarianceStep EstimateVarianceComponents(const BuiltProblem& built,
                                        const NormalEquations& normal,
                                        const NoiseModel& declared,
                                        const VarianceOptions& options,
                                        const VarianceStepOptions& step,
                                        NoiseModel* noise) {
  std::vector<int> row_group;
  const std::vector<GroupSums> sums = SumGroups(built, normal, &row_group);
  // Helmert's matrix where it is affordable: the estimates' sigmas (how groups trade off), and the exact
  // information of Fisher scoring on the robot and CAD factors. Its diagonal approximation, sum(r),
  // overstates what a group of small redundancy numbers knows (sum R_ij^2 << sum R_ii): scoring on it takes
  // steps too short by that ratio. Cameras keep the approximation in their two-part step: their redundancy
  // numbers are near 1.
  const std::optional<Eigen::MatrixXd> exact =
      step.exact_information
          ? normal.HelmertMatrix(row_group, static_cast<int>(sums.size()), options.max_helmert_parameters)
          : std::nullopt;
  const std::vector<double> factor_variance = FactorVariances(sums, exact, options.min_redundancy);
  const StepInput in{sums, exact, factor_variance, declared, options, step};
  VarianceStep out;
  for (int k = 0; k < built.groups.size(); ++k) {
    if (sums[k].rows == 0) continue;
    const NoiseGroup& group = built.groups[k];
    if (group.model == NoiseGroup::Model::kCamera)
      CameraStep(in, k, group, noise, &out);
    else
      FactorStep(in, k, group, noise, &out);
  }
  return out;
}

bool ConfirmsDeclared(const NoiseGroupEstimate& e) {
  if (!e.estimable || e.oblique_px > 0 || !(e.declared > 0) || e.undeclared) return false;
  const double factor = (e.estimated / e.declared) * (e.estimated / e.declared);
  // The estimate's own degrees of freedom: 2 / var(factor), from its sigma (which counts what the group
  // trades with others, e.g. the robot's rotation with its translation), never more than its redundancy.
  double nu = e.redundancy;
  if (e.estimated_sigma > 0)
    nu = std::min(nu, 0.5 * (e.estimated / e.estimated_sigma) * (e.estimated / e.estimated_sigma));
  // An estimate too uncertain to refute the declared value (within two of its own sigmas) confirms it too:
  // below one degree of freedom the chi-square interval is no longer a fair test.
  if (e.estimated_sigma > 0 && std::abs(e.estimated - e.declared) <= 2.0 * e.estimated_sigma) return true;
  nu = std::max(nu, 1.0);
  // Lopsided: an estimate below the declared value replaces it only beyond the 99.9 % bound, one above it
  // beyond 97.5 %. Tightening on a chance-low estimate makes the covariance overconfident (a handful of CAD
  // residuals drawn low put the objects' NEES at 3-5), loosening on a chance-high one only makes it cautious.
  return factor >= ChiSquareQuantile(0.001, nu) / nu && factor <= ChiSquareQuantile(0.975, nu) / nu;
}

}  // namespace cellcal
