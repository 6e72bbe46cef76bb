// Implementation of the structured normal equations (see normal_equations.h).
#include "solver/normal_equations.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <thread>

namespace cellcal {

NormalEquations::NormalEquations(const CellProblem& cp,
                                 BuiltProblem* built,
                                 ParameterValues* values,
                                 double eigen_threshold) {
  groups_.resize(cp.num_snapshots());
  group_columns_.assign(cp.num_snapshots(), 0);
  for (int i = 0; i < cp.num_frames(); ++i) {
    if (!built->frame_in_problem[i]) continue;
    const FrameInfo& f = cp.frame(FrameId(i));
    CovarianceBlock b;
    b.data = values->poses[i].data();
    b.frame = FrameId(i);
    b.label = f.name;
    const std::vector<int> axes = built->freedom[i].Axes();
    b.tangent = static_cast<int>(axes.size());
    b.to_report = Eigen::MatrixXd::Zero(6, b.tangent);
    // Ceres' quaternion tangent is half the rotation vector.
    for (int j = 0; j < b.tangent; ++j) b.to_report(axes[j], j) = axes[j] < 3 ? 2.0 : 1.0;
    if (f.per_snapshot()) {
      b.group = f.snapshot;
      b.column = group_columns_[f.snapshot];
      group_columns_[f.snapshot] += b.tangent;
      groups_[f.snapshot].push_back(b);
    } else {
      b.column = ns_;
      ns_ += b.tangent;
      statics_.push_back(b);
    }
  }
  for (size_t c = 0; c < built->intrinsics_manifold.size(); ++c) {
    CovarianceBlock b;
    b.pose = false;
    b.camera = static_cast<int>(c);
    b.data = values->intrinsics[c].data();
    b.label = "intrinsics/" + cp.cell().cameras[c].name;
    b.tangent = built->intrinsics_manifold[c]->TangentSize();
    Eigen::Matrix<double, 18, Eigen::Dynamic, Eigen::RowMajor> plus(18, b.tangent);
    built->intrinsics_manifold[c]->PlusJacobian(b.data, plus.data());
    b.to_report = plus;
    b.column = ns_;
    ns_ += b.tangent;
    statics_.push_back(b);
  }
  const auto t0 = std::chrono::steady_clock::now();
  Accumulate(*built->problem, built->blocks);
  const auto t1 = std::chrono::steady_clock::now();
  Eliminate(eigen_threshold);
  const auto t2 = std::chrono::steady_clock::now();
  Invert(cp, eigen_threshold);
  const auto t3 = std::chrono::steady_clock::now();
  auto s = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
  VLOG(1) << "normal equations: accumulate " << s(t0, t1) << " s, eliminate " << s(t1, t2) << " s, invert "
          << s(t2, t3) << " s";
}

int NormalEquations::SplitRow(int r,
                              std::vector<std::pair<int, double>>* static_entries,
                              std::vector<std::pair<int, double>>* group_entries) const {
  static_entries->clear(), group_entries->clear();
  const ceres::CRSMatrix& jac = jacobian_;
  int g = -1;
  for (int i = jac.rows[r]; i < jac.rows[r + 1]; ++i) {
    const int c = jac.cols[i];
    if (c < ns_)
      static_entries->emplace_back(c, jac.values[i]);
    else
      g = col_group_[c - ns_], group_entries->emplace_back(col_local_[c - ns_], jac.values[i]);
  }
  return g;
}

void NormalEquations::Accumulate(ceres::Problem& problem, const std::vector<ceres::ResidualBlockId>& blocks) {
  std::vector<double*> order;
  for (const CovarianceBlock& b : statics_) order.push_back(b.data);
  for (size_t g = 0; g < groups_.size(); ++g) {
    for (const CovarianceBlock& b : groups_[g]) order.push_back(b.data);
    for (int i = 0; i < group_columns_[g]; ++i)
      col_group_.push_back(static_cast<int>(g)), col_local_.push_back(i);
  }
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = order;
  eo.residual_blocks = blocks;
  eo.apply_loss_function = true;
  eo.num_threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  double cost = 0;
  const auto t0 = std::chrono::steady_clock::now();
  problem.Evaluate(eo, &cost, &residuals_, nullptr, &jacobian_);
  VLOG(1) << "normal equations: evaluate "
          << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s";
  int row = 0;
  for (ceres::ResidualBlockId b : blocks) {
    block_first_row_.push_back(row);
    row += problem.GetCostFunctionForResidualBlock(b)->num_residuals();
  }
  A_ = Eigen::MatrixXd::Zero(ns_, ns_);
  B_.resize(groups_.size());
  for (size_t g = 0; g < groups_.size(); ++g)
    C_.push_back(Eigen::MatrixXd::Zero(group_columns_[g], group_columns_[g]));
  std::vector<std::pair<int, double>> s_entries, e_entries;
  const ceres::CRSMatrix& jac = jacobian_;
  for (int r = 0; r < jac.num_rows; ++r) {
    const int g = SplitRow(r, &s_entries, &e_entries);
    for (const auto& [a, va] : s_entries)
      for (const auto& [b, vb] : s_entries) A_(a, b) += va * vb;
    if (g < 0) continue;
    for (const auto& [a, va] : e_entries)
      for (const auto& [b, vb] : e_entries) C_[g](a, b) += va * vb;
    for (const auto& [a, va] : s_entries) {
      auto it = B_[g].find(a);
      if (it == B_[g].end()) it = B_[g].emplace(a, Eigen::VectorXd::Zero(group_columns_[g])).first;
      for (const auto& [b, vb] : e_entries) it->second[b] += va * vb;
    }
  }
}

void NormalEquations::Eliminate(double eigen_threshold) {
  eliminated_.resize(groups_.size());
  S_ = A_;
  for (size_t g = 0; g < groups_.size(); ++g) {
    if (group_columns_[g] == 0) continue;
    // Scaled to a unit diagonal, so that a block whose parameters are known on different scales (a flange
    // held by its prior, seen closely by one camera) is judged by what is missing, not by the spread.
    const Eigen::VectorXd d = C_[g].diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(d.asDiagonal() * C_[g] * d.asDiagonal());
    const double lmax = std::max(es.eigenvalues().maxCoeff(), 1e-300);
    if (es.eigenvalues().minCoeff() < eigen_threshold * lmax) {
      for (const CovarianceBlock& b : groups_[g])
        unobservable_.push_back(b.label +
                                " is not determined by its observations (too few points in that snapshot)");
      continue;
    }
    Eliminated& e = eliminated_[g];
    e.C_inv =
        d.asDiagonal() *
        (es.eigenvectors() * es.eigenvalues().cwiseInverse().asDiagonal() * es.eigenvectors().transpose()) *
        d.asDiagonal();
    for (const auto& [c, v] : B_[g]) e.touched.push_back(c);
    e.B.resize(e.touched.size(), group_columns_[g]);
    for (size_t i = 0; i < e.touched.size(); ++i) e.B.row(i) = B_[g].at(e.touched[i]).transpose();
    const Eigen::MatrixXd update = e.B * e.C_inv * e.B.transpose();
    for (size_t i = 0; i < e.touched.size(); ++i)
      for (size_t j = 0; j < e.touched.size(); ++j) S_(e.touched[i], e.touched[j]) -= update(i, j);
  }
}

void NormalEquations::Invert(const CellProblem& cp, double eigen_threshold) {
  // Observability: eigenvalues of S scaled to a unit diagonal. The eigenvalues alone first (several times
  // cheaper than with the vectors); the vectors only to describe what is not determined.
  Eigen::VectorXd dinv = Eigen::VectorXd::Zero(ns_);
  bool zero_diagonal = false;
  for (int i = 0; i < ns_; ++i) {
    dinv[i] = S_(i, i) > 0 ? 1.0 / std::sqrt(S_(i, i)) : 0.0;
    zero_diagonal = zero_diagonal || !(S_(i, i) > 0);
  }
  sigma_ = Eigen::MatrixXd::Zero(ns_, ns_);
  // No static block (every one held, e.g. a fixed camera looking at free boards): only per-snapshot blocks.
  if (ns_ == 0) return;
  const Eigen::MatrixXd scaled = dinv.asDiagonal() * S_ * dinv.asDiagonal();
  if (!zero_diagonal) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> values(scaled, Eigen::EigenvaluesOnly);
    const double lmax = std::max(values.eigenvalues().maxCoeff(), 1e-300);
    if (values.eigenvalues().minCoeff() >= eigen_threshold * lmax) {
      const Eigen::LLT<Eigen::MatrixXd> llt(scaled);
      if (llt.info() == Eigen::Success) {
        sigma_ = dinv.asDiagonal() * llt.solve(Eigen::MatrixXd::Identity(ns_, ns_)) * dinv.asDiagonal();
        return;
      }
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(scaled);
  const double lmax = std::max(es.eigenvalues().maxCoeff(), 1e-300);
  for (int i = 0; i < ns_; ++i) {
    const bool zero = S_(i, i) <= 0;
    if (!zero && es.eigenvalues()[i] >= eigen_threshold * lmax) continue;
    Eigen::VectorXd v =
        zero ? Eigen::VectorXd::Unit(ns_, i) : Eigen::VectorXd(dinv.asDiagonal() * es.eigenvectors().col(i));
    unobservable_.push_back(DescribeUnobservable(cp, statics_, v.normalized()));
  }
  if (!unobservable_.empty()) return;
  sigma_ =
      dinv.asDiagonal() *
      (es.eigenvectors() * es.eigenvalues().cwiseInverse().asDiagonal() * es.eigenvectors().transpose()) *
      dinv.asDiagonal();
}

Eigen::MatrixXd NormalEquations::GroupCovariance(int g) const {
  // C^-1 + C^-1 B^T Sigma B C^-1 (unscaled).
  const Eliminated& e = eliminated_[g];
  if (group_columns_[g] == 0 || e.C_inv.size() == 0) return Eigen::MatrixXd();
  Eigen::MatrixXd sub(e.touched.size(), e.touched.size());
  for (size_t i = 0; i < e.touched.size(); ++i)
    for (size_t j = 0; j < e.touched.size(); ++j) sub(i, j) = sigma_(e.touched[i], e.touched[j]);
  const Eigen::MatrixXd K = e.C_inv * e.B.transpose();
  return e.C_inv + K * sub * K.transpose();
}

std::vector<double> NormalEquations::Redundancy() const {
  CHECK(observable()) << "redundancy numbers of an unobservable problem";
  // Per group: its covariance, and the cross covariance with the static columns it touches,
  // Sigma_se = -Sigma(touched, touched) B_g C_g^-1.
  std::vector<Eigen::MatrixXd> group_cov(groups_.size()), cross(groups_.size());
  std::vector<std::map<int, int>> touched_index(groups_.size());
  for (size_t g = 0; g < groups_.size(); ++g) {
    const Eliminated& e = eliminated_[g];
    if (e.C_inv.size() == 0) continue;
    group_cov[g] = GroupCovariance(static_cast<int>(g));
    Eigen::MatrixXd sub(e.touched.size(), e.touched.size());
    for (size_t i = 0; i < e.touched.size(); ++i) {
      touched_index[g][e.touched[i]] = static_cast<int>(i);
      for (size_t j = 0; j < e.touched.size(); ++j) sub(i, j) = sigma_(e.touched[i], e.touched[j]);
    }
    cross[g] = -sub * e.B * e.C_inv;
  }
  const ceres::CRSMatrix& jac = jacobian_;
  std::vector<double> out(jac.num_rows, 1.0);
  std::vector<std::pair<int, double>> s_entries, e_entries;
  for (int r = 0; r < jac.num_rows; ++r) {
    const int g = SplitRow(r, &s_entries, &e_entries);
    double h = 0;
    for (const auto& [a, va] : s_entries)
      for (const auto& [b, vb] : s_entries) h += va * vb * sigma_(a, b);
    if (g >= 0 && group_cov[g].size() > 0) {
      for (const auto& [a, va] : e_entries)
        for (const auto& [b, vb] : e_entries) h += va * vb * group_cov[g](a, b);
      for (const auto& [a, va] : s_entries) {
        const int t = touched_index[g].at(a);
        for (const auto& [b, vb] : e_entries) h += 2 * va * vb * cross[g](t, b);
      }
    }
    out[r] = 1.0 - h;
  }
  return out;
}

std::optional<Eigen::MatrixXd> NormalEquations::HelmertMatrix(const std::vector<int>& row_group,
                                                              int num_groups,
                                                              int max_parameters) const {
  const int n = jacobian_.num_cols;
  if (n > max_parameters || !observable()) return std::nullopt;
  // Dense normal matrix per group, and all together.
  std::vector<Eigen::MatrixXd> N(num_groups, Eigen::MatrixXd::Zero(n, n));
  Eigen::MatrixXd all = Eigen::MatrixXd::Zero(n, n);
  std::vector<long> rows(num_groups, 0);
  for (int r = 0; r < jacobian_.num_rows; ++r) {
    Eigen::MatrixXd* target = row_group[r] >= 0 ? &N[row_group[r]] : nullptr;
    if (row_group[r] >= 0) ++rows[row_group[r]];
    for (int i = jacobian_.rows[r]; i < jacobian_.rows[r + 1]; ++i)
      for (int j = jacobian_.rows[r]; j < jacobian_.rows[r + 1]; ++j) {
        const double v = jacobian_.values[i] * jacobian_.values[j];
        all(jacobian_.cols[i], jacobian_.cols[j]) += v;
        if (target) (*target)(jacobian_.cols[i], jacobian_.cols[j]) += v;
      }
  }
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(all);
  if (ldlt.info() != Eigen::Success) return std::nullopt;
  std::vector<Eigen::MatrixXd> M(num_groups);
  for (int k = 0; k < num_groups; ++k)
    if (rows[k] > 0) M[k] = ldlt.solve(N[k]);  // Sigma N_k
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(num_groups, num_groups);
  for (int k = 0; k < num_groups; ++k) {
    if (rows[k] == 0) continue;
    for (int l = k; l < num_groups; ++l) {
      if (rows[l] == 0) continue;
      // tr(Sigma N_k Sigma N_l) = sum of the elementwise product of M_k and M_l^T.
      double t = (M[k].array() * M[l].transpose().array()).sum();
      if (k == l) t += rows[k] - 2.0 * M[k].trace();
      H(k, l) = H(l, k) = t;
    }
  }
  return H;
}

}  // namespace cellcal
