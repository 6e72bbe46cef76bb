// Implementation of the covariance (see covariance.h): J^T J accumulated block by block, the per-snapshot
// blocks eliminated by their Schur complement, observability from the eigenvalues of that complement, and the
// covariance of every block converted from its tangent to the reported convention.
#include "solver/covariance.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <thread>

#include "solver/families/families.h"
#include "solver/noise_groups.h"
#include "solver/normal_equations.h"
#include "solver/problem_builder.h"

namespace cellcal {
namespace {

constexpr double kStrongCorrelation = 0.95;

}  // namespace

Eigen::MatrixXd TangentCovariance(const CovarianceBlock& b, const Eigen::MatrixXd& ambient) {
  const int n = static_cast<int>(ambient.rows());
  const Eigen::MatrixXd P = b.to_report.topRows(n);  // d ambient / d tangent
  const Eigen::MatrixXd pinv = (P.transpose() * P).ldlt().solve(P.transpose());
  return pinv * ambient * pinv.transpose();
}

namespace {

// The covariance that intrinsics held fixed but uncertain add to the static blocks (tangent, over the
// columns of `fixed`): G C_k G^T with G = A^-1 B, A^-1 the fixed problem's static covariance and B the
// information between the static poses and the intrinsics, both after the per-snapshot blocks are
// eliminated (so G is the sensitivity with the snapshots re-estimated). None when no camera has a covariance.
std::optional<Eigen::MatrixXd> IntrinsicsPart(const CellProblem& cp,
                                              const SolveOptions& sopt,
                                              const NoiseModel& noise,
                                              const ParameterTable& values,
                                              const std::vector<char>& dropped,
                                              const CovarianceOptions& copt,
                                              const NormalEquations& fixed) {
  std::vector<std::optional<Eigen::MatrixXd>> covariance(cp.num_cameras());
  bool any = false;
  for (int c = 0; c < cp.num_cameras(); ++c) {
    covariance[c] = IntrinsicsCovariance(cp.cell().cameras[c]);
    any = any || covariance[c].has_value();
  }
  if (!any) return std::nullopt;
  SolveOptions refined = sopt;
  refined.refine_intrinsics = true;
  ParameterTable copy = RegisterUnknowns(cp, refined, values.Poses(),
                                         values.Intrinsics(DeclaredIntrinsics(cp.cell())), &values);
  BuiltProblem built = BuildProblem(cp, refined, noise, &copy, dropped);
  const NormalEquations with(cp, &built, &copy, copt.eigen_threshold, sopt.threads);
  const int nx = fixed.static_columns();
  const Eigen::MatrixXd& S = with.StaticInformation();
  // The intrinsics columns of the cameras with a covariance, and that covariance in their tangent.
  std::vector<std::pair<int, Eigen::MatrixXd>> columns;  // first column, tangent covariance
  int nk = 0;
  for (const CovarianceBlock& b : with.statics()) {
    if (b.pose || !covariance[b.camera] || b.tangent == 0) continue;
    columns.emplace_back(b.column, TangentCovariance(b, *covariance[b.camera]));
    nk += b.tangent;
  }
  if (nk == 0) return std::nullopt;
  Eigen::MatrixXd B(nx, nk), Ck = Eigen::MatrixXd::Zero(nk, nk);
  int k = 0;
  for (const auto& [column, c] : columns) {
    const int t = static_cast<int>(c.rows());
    B.middleCols(k, t) = S.block(0, column, nx, t);
    Ck.block(k, k, t, t) = c;
    k += t;
  }
  const Eigen::MatrixXd G = fixed.StaticCovariance() * B;
  return Eigen::MatrixXd(G * Ck * G.transpose());
}

// Where every static block's reported rows start (report->parameters, in the order of `statics`); returns
// the number of reported rows.
int LayOutStatics(const std::vector<CovarianceBlock>& statics, CovarianceReport* report) {
  int rows = 0;
  for (const CovarianceBlock& b : statics) {
    report->parameters.push_back({b.kind, b.owner, b.label, b.row_names, rows, Eigen::MatrixXd()});
    rows += static_cast<int>(b.to_report.rows());
  }
  return rows;
}

// T Sigma T^T with T block-diagonal (each block's tangent to its reported convention), block pair by block
// pair: the dense product costs 2 n^3 (4.6 GFlop for a cell of 1320 static columns), this n^2 x 12.
Eigen::MatrixXd InReported(const std::vector<CovarianceBlock>& statics,
                           const CovarianceReport& report,
                           int rows,
                           const Eigen::MatrixXd& tangent) {
  Eigen::MatrixXd out(rows, rows);
  for (size_t i = 0; i < statics.size(); ++i) {
    const CovarianceBlock& a = statics[i];
    const int oa = report.parameters[i].offset;
    const Eigen::MatrixXd ta = a.to_report * tangent.middleRows(a.column, a.tangent);
    for (size_t j = 0; j < statics.size(); ++j) {
      const CovarianceBlock& b = statics[j];
      out.block(oa, report.parameters[j].offset, a.to_report.rows(), b.to_report.rows()) =
          ta.middleCols(b.column, b.tangent) * b.to_report.transpose();
    }
  }
  return out;
}

// The static blocks in the reported convention: the joint covariance, each unknown's, each pose's (with the
// part the fixed intrinsics add, `considered`, where there is one).
void ReportStatics(const CellProblem& cp,
                   const std::vector<CovarianceBlock>& statics,
                   const Eigen::MatrixXd& sigma,
                   const Eigen::MatrixXd& considered,
                   CovarianceReport* report) {
  const int rows = LayOutStatics(statics, report);
  report->static_covariance = InReported(statics, *report, rows, sigma);
  for (ParameterCovariance& p : report->parameters) {
    const int n = static_cast<int>(p.row_names.size());
    p.covariance = report->static_covariance.block(p.offset, p.offset, n, n);
  }
  const Eigen::MatrixXd from_intrinsics =
      considered.size() ? InReported(statics, *report, rows, considered) : Eigen::MatrixXd();
  for (size_t k = 0; k < statics.size(); ++k) {
    const CovarianceBlock& b = statics[k];
    if (!b.pose) continue;
    const FrameInfo& f = cp.frame(b.frame);
    const int o = report->parameters[k].offset;
    BlockCovariance block{b.frame, f.name, f.kind, false, report->static_covariance.block<6, 6>(o, o)};
    if (from_intrinsics.size()) block.from_intrinsics = from_intrinsics.block<6, 6>(o, o);
    report->blocks.push_back(block);
  }
}

// The per-snapshot poses (flange and board) given the static blocks.
void ReportPerSnapshot(const CellProblem& cp,
                       const NormalEquations& normal,
                       double variance_factor,
                       CovarianceReport* report) {
  for (size_t g = 0; g < normal.groups().size(); ++g) {
    const Eigen::MatrixXd cov = variance_factor * normal.GroupCovariance(static_cast<int>(g));
    if (cov.size() == 0) continue;
    for (const CovarianceBlock& b : normal.groups()[g]) {
      if (!b.pose) continue;  // a view's own effect: a nuisance of its snapshot
      const FrameInfo& f = cp.frame(b.frame);
      const Matrix6d c =
          b.to_report * cov.block(b.column, b.column, b.tangent, b.tangent) * b.to_report.transpose();
      report->blocks.push_back({b.frame, f.name, f.kind, true, c});
    }
  }
}

// The strongest correlations between parameters of different static blocks (the 50 strongest only: a large
// cell has hundreds of thousands above the limit).
std::vector<StrongCorrelation> StrongCorrelations(const std::vector<CovarianceBlock>& statics,
                                                  const CovarianceReport& report) {
  const Eigen::MatrixXd& C = report.static_covariance;
  const int rows = static_cast<int>(C.rows());
  std::vector<std::string> row_name(rows);
  std::vector<int> owner(rows);
  for (size_t k = 0; k < statics.size(); ++k) {
    const CovarianceBlock& b = statics[k];
    const int o = report.parameters[k].offset;
    for (int r = 0; r < b.to_report.rows(); ++r)
      row_name[o + r] = b.label + "." + b.RowName(r), owner[o + r] = static_cast<int>(k);
  }
  std::vector<std::pair<double, std::pair<int, int>>> strong;
  for (int i = 0; i < rows; ++i)
    for (int j = i + 1; j < rows; ++j) {
      if (owner[i] == owner[j] || !(C(i, i) > 0) || !(C(j, j) > 0)) continue;
      const double rho = C(i, j) / std::sqrt(C(i, i) * C(j, j));
      if (std::abs(rho) > kStrongCorrelation) strong.push_back({std::abs(rho), {i, j}});
    }
  const size_t kept = std::min<size_t>(strong.size(), 50);
  std::partial_sort(strong.begin(), strong.begin() + kept, strong.end(), std::greater<>());
  strong.resize(kept);
  std::vector<StrongCorrelation> out;
  for (size_t k = 0; k < strong.size(); ++k) {
    const int i = strong[k].second.first, j = strong[k].second.second;
    out.push_back({row_name[i], row_name[j], C(i, j) / std::sqrt(C(i, i) * C(j, j))});
  }
  return out;
}

CovarianceReport Compute(const CellProblem& cp,
                         const SolveOptions& sopt,
                         const NoiseModel& noise,
                         ParameterTable* values,
                         const std::vector<char>& dropped,
                         const CovarianceOptions& copt,
                         double variance_factor,
                         std::shared_ptr<NormalEquations> given = nullptr) {
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  CovarianceReport report;
  report.variance_factor = variance_factor;
  std::shared_ptr<NormalEquations> at = std::move(given);
  if (at) {
    at->Rebind(values);
  } else {
    BuiltProblem built = BuildProblem(cp, sopt, noise, values, dropped);
    at = std::make_shared<NormalEquations>(cp, &built, values, copt.eigen_threshold, sopt.threads);
  }
  const NormalEquations& normal = *at;
  VLOG(1) << "covariance: normal equations at " << elapsed() << " s";
  report.unobservable = normal.unobservable();
  report.observable = normal.observable();
  if (!report.observable) {
    report.seconds = elapsed();
    return report;
  }
  // Tangent covariance of the static blocks, then in the reported convention.
  Eigen::MatrixXd sigma = normal.StaticCovariance() * variance_factor;
  Eigen::MatrixXd considered;  // the intrinsics' part of sigma
  if (copt.consider_intrinsics && !sopt.refine_intrinsics)
    if (auto part = IntrinsicsPart(cp, sopt, noise, *values, dropped, copt, normal)) {
      considered = std::move(*part);
      sigma += considered;
      report.intrinsics_considered = true;
    }
  ReportStatics(cp, normal.statics(), sigma, considered, &report);
  if (copt.per_snapshot) ReportPerSnapshot(cp, normal, variance_factor, &report);
  VLOG(1) << "covariance: every block at " << elapsed() << " s";
  report.strong = StrongCorrelations(normal.statics(), report);
  report.seconds = elapsed();
  return report;
}

// The degrees of freedom of a learned group's estimate (as ConfirmsDeclared counts them), and whether the
// solve used it rather than the declared value.
double EstimateDof(const NoiseGroupEstimate& e) {
  double nu = e.redundancy;
  if (e.estimated_sigma > 0)
    nu = std::min(nu, 0.5 * (e.estimated / e.estimated_sigma) * (e.estimated / e.estimated_sigma));
  return nu;
}
bool UsesEstimate(const NoiseGroupEstimate& e) {
  return e.declared > 0 && std::abs(e.used - e.declared) > 1e-9 * e.declared;
}

// out += k (to - from), block by block (reports of one problem list the same blocks in the same order).
void AddScaledDifference(const CovarianceReport& from,
                         const CovarianceReport& to,
                         double k,
                         CovarianceReport* out) {
  CHECK_EQ(from.blocks.size(), to.blocks.size());
  CHECK_EQ(from.parameters.size(), to.parameters.size());
  out->static_covariance += k * (to.static_covariance - from.static_covariance);
  for (size_t i = 0; i < out->parameters.size(); ++i)
    out->parameters[i].covariance += k * (to.parameters[i].covariance - from.parameters[i].covariance);
  for (size_t i = 0; i < out->blocks.size(); ++i)
    out->blocks[i].covariance += k * (to.blocks[i].covariance - from.blocks[i].covariance);
}

// The learned noise's own uncertainty (CovarianceOptions::learned_noise_uncertainty): with weights from an
// estimated variance s^2 the estimate's true covariance is sum_g (sigma_g^2 / s_g^2) D_g, D_g = Sigma A_g
// Sigma the part group g's rows contribute (d Sigma / d log s_g^2), and sigma_g^2 / s_g^2 averages nu / (nu -
// 2). Only the factor groups: a camera's pixels are learned from thousands of residuals (factor 1 + 1e-3 or
// less).
void WidenForLearnedNoise(const SolveResult& r,
                          ParameterTable* values,
                          const CovarianceOptions& copt,
                          double variance_factor,
                          CovarianceReport* report) {
  constexpr double kStep = 0.01;  // relative change of the group's variance for the finite difference
  const NoiseGroups groups = RegisterNoiseGroups(*r.problem, r.options);
  const NoiseModel declared = NoiseModel::Declared(r.problem->cell());
  const CovarianceReport at_solution = *report;
  for (const NoiseGroupEstimate& e : r.noise_estimates) {
    if (e.group < 0 || e.group >= groups.size() || !UsesEstimate(e)) continue;
    const NoiseGroup& group = groups[e.group];
    if (group.model != NoiseGroup::Model::kFactor) continue;
    const double nu = EstimateDof(e);
    const double factor = nu > 2 ? std::min(nu / (nu - 2), kMaxLearnedNoiseFactor) : kMaxLearnedNoiseFactor;
    if (factor < 1.001) continue;
    NoiseModel perturbed = r.noise;
    group.apply(group.factor(r.noise, declared) * (1 + kStep), declared, &perturbed);
    const CovarianceReport moved =
        Compute(*r.problem, r.options, perturbed, values, r.dropped, copt, variance_factor);
    if (!moved.observable) continue;
    AddScaledDifference(at_solution, moved, (factor - 1) / std::log1p(kStep), report);
    report->learned_noise.push_back({e.name, nu, factor});
  }
}

}  // namespace

Eigen::Vector3d BlockCovariance::sigma_rotation_deg() const {
  return covariance.diagonal().head<3>().cwiseSqrt() * RadToDeg(1.0);
}
Eigen::Vector3d BlockCovariance::sigma_translation_mm() const {
  return covariance.diagonal().tail<3>().cwiseSqrt() * 1e3;
}

double BlockCovariance::intrinsics_share_translation() const {
  const double total = covariance.bottomRightCorner<3, 3>().trace();
  return total > 0 ? from_intrinsics.bottomRightCorner<3, 3>().trace() / total : 0.0;
}

double BlockCovariance::intrinsics_share_rotation() const {
  const double total = covariance.topLeftCorner<3, 3>().trace();
  return total > 0 ? from_intrinsics.topLeftCorner<3, 3>().trace() / total : 0.0;
}

const BlockCovariance* CovarianceReport::Find(FrameId frame) const {
  for (const auto& b : blocks)
    if (b.frame == frame) return &b;
  return nullptr;
}

const BlockCovariance* CovarianceReport::Find(const std::string& name) const {
  for (const auto& b : blocks)
    if (b.name == name) return &b;
  return nullptr;
}

const ParameterCovariance* CovarianceReport::Find(const std::string& kind, int owner) const {
  for (const ParameterCovariance& p : parameters)
    if (p.kind == kind && p.owner == owner) return &p;
  return nullptr;
}

Matrix18d CovarianceReport::Intrinsics(int camera) const {
  const ParameterCovariance* p = Find(kIntrinsicsKind, camera);
  return p ? Matrix18d(p->covariance) : Matrix18d::Zero();
}

Vector6d TangentError(const Pose& truth, const Pose& estimate) {
  Vector6d e;
  e.head<3>() = RotationVectorFromQuaternion(estimate.rotation * truth.rotation.conjugate());
  e.tail<3>() = estimate.translation - truth.translation;
  return e;
}

std::optional<double> Nees(const Vector6d& error, const Matrix6d& covariance) {
  std::vector<int> free;
  for (int i = 0; i < 6; ++i)
    if (covariance(i, i) > 0) free.push_back(i);
  const int k = static_cast<int>(free.size());
  Eigen::MatrixXd c(k, k);
  Eigen::VectorXd e(k);
  for (int i = 0; i < k; ++i) {
    e[i] = error[free[i]];
    for (int j = 0; j < k; ++j) c(i, j) = covariance(free[i], free[j]);
  }
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(c);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return std::nullopt;
  return e.dot(ldlt.solve(e));
}

CovarianceReport ComputeCovariance(const SolveResult& r,
                                   const CovarianceOptions& copt,
                                   std::shared_ptr<NormalEquations> at_answer) {
  CHECK(r.problem) << "a solve result without its problem";
  ParameterTable values = RegisterUnknowns(*r.problem, r.options, r.poses, r.intrinsics, &r.parameters);
  const double factor = copt.noise_known ? 1.0 : r.sigma0 * r.sigma0;
  if (r.options.loss != SolveOptions::Loss::kNone || copt.eigen_threshold != r.options.eigen_threshold)
    at_answer.reset();
  CovarianceReport report =
      Compute(*r.problem, r.options, r.noise, &values, r.dropped, copt, factor, std::move(at_answer));
  if (copt.learned_noise_uncertainty && report.observable)
    WidenForLearnedNoise(r, &values, copt, factor, &report);
  return report;
}

CovarianceReport CovarianceAtPoses(const CellProblem& cp,
                                   const std::vector<Pose>& poses,
                                   const SolveOptions& sopt,
                                   const NoiseModel* noise,
                                   const std::function<void(ParameterTable*)>& set_unknowns) {
  ParameterTable values = RegisterUnknowns(cp, sopt, poses, DeclaredIntrinsics(cp.cell()));
  if (set_unknowns) set_unknowns(&values);
  SolveOptions plain = sopt;
  plain.loss = SolveOptions::Loss::kNone;
  CovarianceOptions copt;
  copt.noise_known = true;
  copt.per_snapshot = false;
  return Compute(cp, plain, noise ? *noise : NoiseModel::Declared(cp.cell()), &values,
                 std::vector<char>(cp.num_observations(), 0), copt, 1.0);
}

}  // namespace cellcal
