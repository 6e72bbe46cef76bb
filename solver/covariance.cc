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
#include <map>
#include <thread>

#include "solver/observability.h"
#include "solver/problem_builder.h"

namespace cellcal {
namespace {

constexpr double kStrongCorrelation = 0.95;

// The free parameter blocks of a built problem: the static ones (camera, target, object poses, intrinsics)
// first, then the per-snapshot ones grouped by snapshot.
struct Layout {
  std::vector<CovarianceBlock> statics;
  std::vector<std::vector<CovarianceBlock>> groups;  // per snapshot
  int static_columns = 0;
  std::vector<int> group_columns;  // tangent size of each group
};

Layout MakeLayout(const CellProblem& cp, const BuiltProblem& built, ParameterValues* values) {
  Layout layout;
  layout.groups.resize(cp.num_snapshots());
  layout.group_columns.assign(cp.num_snapshots(), 0);
  for (int i = 0; i < cp.num_frames(); ++i) {
    if (!built.frame_in_problem[i]) continue;
    const FrameInfo& f = cp.frame(FrameId(i));
    CovarianceBlock b;
    b.data = values->poses[i].data();
    b.frame = FrameId(i);
    b.label = f.name;
    const std::vector<int> axes = built.freedom[i].Axes();
    b.tangent = static_cast<int>(axes.size());
    b.to_report = Eigen::MatrixXd::Zero(6, b.tangent);
    // Ceres' quaternion tangent is half the rotation vector.
    for (int j = 0; j < b.tangent; ++j) b.to_report(axes[j], j) = axes[j] < 3 ? 2.0 : 1.0;
    if (f.per_snapshot()) {
      b.group = f.snapshot;
      b.column = layout.group_columns[f.snapshot];
      layout.group_columns[f.snapshot] += b.tangent;
      layout.groups[f.snapshot].push_back(b);
    } else {
      b.column = layout.static_columns;
      layout.static_columns += b.tangent;
      layout.statics.push_back(b);
    }
  }
  for (size_t c = 0; c < built.intrinsics_manifold.size(); ++c) {
    CovarianceBlock b;
    b.pose = false;
    b.camera = static_cast<int>(c);
    b.data = values->intrinsics[c].data();
    b.label = "intrinsics/" + cp.cell().cameras[c].name;
    b.tangent = built.intrinsics_manifold[c]->TangentSize();
    Eigen::Matrix<double, 18, Eigen::Dynamic, Eigen::RowMajor> plus(18, b.tangent);
    built.intrinsics_manifold[c]->PlusJacobian(b.data, plus.data());
    b.to_report = plus;
    b.column = layout.static_columns;
    layout.static_columns += b.tangent;
    layout.statics.push_back(b);
  }
  return layout;
}

// J^T J by blocks: A (static x static), C_g (group x group), B_g (static x group, on the static columns it
// touches).
struct Normal {
  Eigen::MatrixXd A;
  std::vector<Eigen::MatrixXd> C;
  std::vector<std::map<int, Eigen::VectorXd>> B;  // static column -> row of B_g
};

Normal Accumulate(ceres::Problem& problem, const Layout& layout) {
  const int ns = layout.static_columns;
  std::vector<double*> order;
  for (const CovarianceBlock& b : layout.statics) order.push_back(b.data);
  // Which group owns each column after the static ones, and where in it.
  std::vector<int> col_group, col_local;
  for (size_t g = 0; g < layout.groups.size(); ++g) {
    for (const CovarianceBlock& b : layout.groups[g]) order.push_back(b.data);
    for (int i = 0; i < layout.group_columns[g]; ++i)
      col_group.push_back(static_cast<int>(g)), col_local.push_back(i);
  }
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = order;
  eo.apply_loss_function = true;
  eo.num_threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  ceres::CRSMatrix jac;
  double cost = 0;
  problem.Evaluate(eo, &cost, nullptr, nullptr, &jac);
  Normal n;
  n.A = Eigen::MatrixXd::Zero(ns, ns);
  n.B.resize(layout.groups.size());
  for (size_t g = 0; g < layout.groups.size(); ++g)
    n.C.push_back(Eigen::MatrixXd::Zero(layout.group_columns[g], layout.group_columns[g]));
  std::vector<std::pair<int, double>> s_entries, e_entries;
  for (int r = 0; r < jac.num_rows; ++r) {
    s_entries.clear(), e_entries.clear();
    int g = -1;
    for (int i = jac.rows[r]; i < jac.rows[r + 1]; ++i) {
      const int c = jac.cols[i];
      if (c < ns)
        s_entries.emplace_back(c, jac.values[i]);
      else
        g = col_group[c - ns], e_entries.emplace_back(col_local[c - ns], jac.values[i]);
    }
    for (const auto& [a, va] : s_entries)
      for (const auto& [b, vb] : s_entries) n.A(a, b) += va * vb;
    if (g < 0) continue;
    for (const auto& [a, va] : e_entries)
      for (const auto& [b, vb] : e_entries) n.C[g](a, b) += va * vb;
    for (const auto& [a, va] : s_entries) {
      auto it = n.B[g].find(a);
      if (it == n.B[g].end()) it = n.B[g].emplace(a, Eigen::VectorXd::Zero(layout.group_columns[g])).first;
      for (const auto& [b, vb] : e_entries) it->second[b] += va * vb;
    }
  }
  return n;
}

// The eliminated group g: C_g^-1 and B_g on the static columns it touches.
struct Eliminated {
  Eigen::MatrixXd C_inv, B;
  std::vector<int> touched;
};

CovarianceReport Compute(const CellProblem& cp,
                         const SolveOptions& sopt,
                         ParameterValues* values,
                         const std::vector<char>& dropped,
                         const CovarianceOptions& copt,
                         double variance_factor) {
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  CovarianceReport report;
  report.variance_factor = variance_factor;
  BuiltProblem built = BuildProblem(cp, sopt, values, dropped);
  const Layout layout = MakeLayout(cp, built, values);
  const Normal normal = Accumulate(*built.problem, layout);
  const int ns = layout.static_columns;
  // Schur complement onto the static blocks.
  std::vector<Eliminated> eliminated(layout.groups.size());
  Eigen::MatrixXd S = normal.A;
  for (size_t g = 0; g < layout.groups.size(); ++g) {
    if (layout.group_columns[g] == 0) continue;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(normal.C[g]);
    const double lmax = std::max(es.eigenvalues().maxCoeff(), 1e-300);
    if (es.eigenvalues().minCoeff() < copt.eigen_threshold * lmax) {
      for (const CovarianceBlock& b : layout.groups[g])
        report.unobservable.push_back(
            b.label + " is not determined by its observations (too few points in that snapshot)");
      continue;
    }
    Eliminated& e = eliminated[g];
    e.C_inv =
        es.eigenvectors() * es.eigenvalues().cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
    for (const auto& [c, v] : normal.B[g]) e.touched.push_back(c);
    e.B.resize(e.touched.size(), layout.group_columns[g]);
    for (size_t i = 0; i < e.touched.size(); ++i) e.B.row(i) = normal.B[g].at(e.touched[i]).transpose();
    const Eigen::MatrixXd update = e.B * e.C_inv * e.B.transpose();
    for (size_t i = 0; i < e.touched.size(); ++i)
      for (size_t j = 0; j < e.touched.size(); ++j) S(e.touched[i], e.touched[j]) -= update(i, j);
  }
  // Observability: eigenvalues of S scaled to a unit diagonal.
  Eigen::VectorXd dinv = Eigen::VectorXd::Zero(ns);
  for (int i = 0; i < ns; ++i) dinv[i] = S(i, i) > 0 ? 1.0 / std::sqrt(S(i, i)) : 0.0;
  // No static block (every one held, e.g. a fixed camera looking at free boards): only per-snapshot blocks.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es;
  if (ns > 0) es.compute(dinv.asDiagonal() * S * dinv.asDiagonal());
  const double lmax = ns > 0 ? std::max(es.eigenvalues().maxCoeff(), 1e-300) : 1.0;
  for (int i = 0; i < ns; ++i) {
    const bool zero_diagonal = S(i, i) <= 0;
    if (!zero_diagonal && es.eigenvalues()[i] >= copt.eigen_threshold * lmax) continue;
    Eigen::VectorXd v = zero_diagonal ? Eigen::VectorXd::Unit(ns, i)
                                      : Eigen::VectorXd(dinv.asDiagonal() * es.eigenvectors().col(i));
    report.unobservable.push_back(DescribeUnobservable(cp, layout.statics, v.normalized()));
  }
  report.observable = report.unobservable.empty();
  if (!report.observable) {
    report.seconds = elapsed();
    return report;
  }
  // Tangent covariance of the static blocks, then in the reported convention.
  Eigen::MatrixXd sigma = Eigen::MatrixXd::Zero(ns, ns);
  if (ns > 0)
    sigma =
        dinv.asDiagonal() *
        (es.eigenvectors() * es.eigenvalues().cwiseInverse().asDiagonal() * es.eigenvectors().transpose()) *
        dinv.asDiagonal();
  sigma *= variance_factor;
  int rows = 0;
  report.frame_offset.assign(cp.num_frames(), -1);
  report.intrinsics_offset.assign(cp.num_cameras(), -1);
  for (const CovarianceBlock& b : layout.statics) {
    (b.pose ? report.frame_offset[b.frame.index()] : report.intrinsics_offset[b.camera]) = rows;
    rows += static_cast<int>(b.to_report.rows());
  }
  Eigen::MatrixXd to_report = Eigen::MatrixXd::Zero(rows, ns);
  for (const CovarianceBlock& b : layout.statics) {
    const int offset = b.pose ? report.frame_offset[b.frame.index()] : report.intrinsics_offset[b.camera];
    to_report.block(offset, b.column, b.to_report.rows(), b.tangent) = b.to_report;
  }
  report.static_covariance = to_report * sigma * to_report.transpose();
  for (const CovarianceBlock& b : layout.statics) {
    if (!b.pose) continue;
    const FrameInfo& f = cp.frame(b.frame);
    const int o = report.frame_offset[b.frame.index()];
    report.blocks.push_back({b.frame, f.name, f.kind, false, report.static_covariance.block<6, 6>(o, o)});
  }
  // Per-snapshot blocks: C^-1 + C^-1 B^T Sigma B C^-1.
  if (copt.per_snapshot)
    for (size_t g = 0; g < layout.groups.size(); ++g) {
      const Eliminated& e = eliminated[g];
      if (layout.group_columns[g] == 0 || e.C_inv.size() == 0) continue;
      Eigen::MatrixXd sub(e.touched.size(), e.touched.size());
      for (size_t i = 0; i < e.touched.size(); ++i)
        for (size_t j = 0; j < e.touched.size(); ++j) sub(i, j) = sigma(e.touched[i], e.touched[j]);
      const Eigen::MatrixXd K = e.C_inv * e.B.transpose();
      const Eigen::MatrixXd cov = variance_factor * e.C_inv + K * sub * K.transpose();
      for (const CovarianceBlock& b : layout.groups[g]) {
        const FrameInfo& f = cp.frame(b.frame);
        const Matrix6d c =
            b.to_report * cov.block(b.column, b.column, b.tangent, b.tangent) * b.to_report.transpose();
        report.blocks.push_back({b.frame, f.name, f.kind, true, c});
      }
    }
  // Strong correlations between parameters of different static blocks.
  std::vector<std::string> row_name(rows);
  std::vector<int> owner(rows);
  for (size_t k = 0; k < layout.statics.size(); ++k) {
    const CovarianceBlock& b = layout.statics[k];
    const int o = b.pose ? report.frame_offset[b.frame.index()] : report.intrinsics_offset[b.camera];
    for (int r = 0; r < b.to_report.rows(); ++r)
      row_name[o + r] = b.label + "." + b.RowName(r), owner[o + r] = static_cast<int>(k);
  }
  const Eigen::MatrixXd& C = report.static_covariance;
  std::vector<std::pair<double, std::pair<int, int>>> strong;
  for (int i = 0; i < rows; ++i)
    for (int j = i + 1; j < rows; ++j) {
      if (owner[i] == owner[j] || !(C(i, i) > 0) || !(C(j, j) > 0)) continue;
      const double rho = C(i, j) / std::sqrt(C(i, i) * C(j, j));
      if (std::abs(rho) > kStrongCorrelation) strong.push_back({std::abs(rho), {i, j}});
    }
  std::sort(strong.rbegin(), strong.rend());
  for (size_t k = 0; k < strong.size() && k < 50; ++k) {
    const int i = strong[k].second.first, j = strong[k].second.second;
    report.strong.push_back({row_name[i], row_name[j], C(i, j) / std::sqrt(C(i, i) * C(j, j))});
  }
  report.seconds = elapsed();
  return report;
}

}  // namespace

Eigen::Vector3d BlockCovariance::sigma_rotation_deg() const {
  return covariance.diagonal().head<3>().cwiseSqrt() * RadToDeg(1.0);
}
Eigen::Vector3d BlockCovariance::sigma_translation_mm() const {
  return covariance.diagonal().tail<3>().cwiseSqrt() * 1e3;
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

Matrix18d CovarianceReport::Intrinsics(int camera) const {
  if (camera >= static_cast<int>(intrinsics_offset.size()) || intrinsics_offset[camera] < 0)
    return Matrix18d::Zero();
  return static_covariance.block<18, 18>(intrinsics_offset[camera], intrinsics_offset[camera]);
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

CovarianceReport ComputeCovariance(const SolveResult& r, const CovarianceOptions& copt) {
  CHECK(r.problem) << "a solve result without its problem";
  ParameterValues values(r.poses, r.intrinsics);
  const double factor = copt.noise_known ? 1.0 : r.sigma0 * r.sigma0;
  return Compute(*r.problem, r.options, &values, r.dropped, copt, factor);
}

CovarianceReport CovarianceAtPoses(const CellProblem& cp,
                                   const std::vector<Pose>& poses,
                                   const SolveOptions& sopt) {
  ParameterValues values(poses, DeclaredIntrinsics(cp.cell()));
  SolveOptions plain = sopt;
  plain.loss = SolveOptions::Loss::kNone;
  CovarianceOptions copt;
  copt.noise_known = true;
  copt.per_snapshot = false;
  return Compute(cp, plain, &values, std::vector<char>(cp.num_observations(), 0), copt, 1.0);
}

}  // namespace cellcal
