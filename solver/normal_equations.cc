// Implementation of the structured normal equations (see normal_equations.h).
#include "solver/normal_equations.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <map>
#include <thread>

#include "problems/parallel.h"

namespace cellcal {

NormalEquations::NormalEquations(
    const CellProblem& cp, BuiltProblem* built, ParameterTable* values, double eigen_threshold, int threads)
    : threads_(threads) {
  groups_.resize(cp.num_snapshots());
  group_columns_.assign(cp.num_snapshots(), 0);
  for (int i = 0; i < values->size(); ++i) {
    if (!built->in_problem[i]) continue;
    const ParameterBlock& p = values->block(i);
    const ceres::Manifold* manifold = built->manifolds[i];
    CovarianceBlock b;
    b.block = i;
    b.data = values->data(i);
    b.kind = p.kind;
    b.owner = p.owner;
    b.pose = p.kind == kPoseKind;
    if (b.pose) b.frame = FrameId(p.owner);
    if (p.kind == kIntrinsicsKind) b.camera = p.owner;
    b.label = p.label;
    b.row_names = p.row_names;
    b.tangent = manifold ? manifold->TangentSize() : p.ambient;
    if (p.reported_from_tangent) {
      b.to_report = p.reported_from_tangent(b.data, manifold);
    } else if (manifold) {
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> plus(p.ambient, b.tangent);
      manifold->PlusJacobian(b.data, plus.data());
      b.to_report = plus;
    } else {
      b.to_report = Eigen::MatrixXd::Identity(p.ambient, p.ambient);
    }
    if (p.snapshot >= 0) {
      b.group = p.snapshot;
      b.column = group_columns_[p.snapshot];
      group_columns_[p.snapshot] += b.tangent;
      groups_[p.snapshot].push_back(b);
    } else {
      b.column = ns_;
      ns_ += b.tangent;
      statics_.push_back(b);
    }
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

namespace {

// A free block's first column and the Jacobian of its manifold's Plus (ambient x tangent).
struct Columns {
  int first = 0;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> plus;
};

// A residual block's parameters, their columns (null for a constant block) and where its rows and entries go.
struct BlockLayout {
  std::vector<double*> params;
  std::vector<const Columns*> cols;
  long first_row = 0, first_entry = 0;
  int rows = 0, row_entries = 0;
};

// The columns of the blocks in `order` (each with its tangent size); a block absent from `problem` keeps its
// columns, with no entries.
std::map<const double*, Columns> ColumnsOf(ceres::Problem& problem,
                                           const std::vector<std::pair<double*, int>>& order) {
  std::map<const double*, Columns> columns;
  int num_columns = 0;
  for (const auto& [p, tangent] : order) {
    if (!problem.HasParameterBlock(p)) {
      num_columns += tangent;
      continue;
    }
    Columns c;
    c.first = num_columns;
    c.plus.resize(problem.ParameterBlockSize(p), problem.ParameterBlockTangentSize(p));
    if (const ceres::Manifold* m = problem.GetManifold(p))
      m->PlusJacobian(p, c.plus.data());
    else
      c.plus.setIdentity();
    num_columns += static_cast<int>(c.plus.cols());
    columns.emplace(p, std::move(c));
  }
  return columns;
}

// Evaluates one block into its rows of the row-compressed Jacobian (columns ascending, as Ceres writes
// them) and of the residuals; false when its cost function fails.
bool EvaluateInto(const ceres::CostFunction* cost,
                  const BlockLayout& b,
                  ceres::CRSMatrix* jac,
                  double* residuals) {
  std::vector<std::vector<double>> ambient(b.params.size());
  std::vector<double*> jacobians(b.params.size(), nullptr);
  for (size_t k = 0; k < b.params.size(); ++k)
    if (b.cols[k]) {
      ambient[k].resize(static_cast<size_t>(b.rows) * cost->parameter_block_sizes()[k]);
      jacobians[k] = ambient[k].data();
    }
  if (!cost->Evaluate(b.params.data(), residuals + b.first_row, jacobians.data())) return false;
  std::vector<size_t> by_column;
  for (size_t k = 0; k < b.params.size(); ++k)
    if (b.cols[k]) by_column.push_back(k);
  std::sort(by_column.begin(), by_column.end(),
            [&](size_t x, size_t y) { return b.cols[x]->first < b.cols[y]->first; });
  for (int r = 0; r < b.rows; ++r) {
    const long row = b.first_row + r;
    long entry = b.first_entry + static_cast<long>(r) * b.row_entries;
    jac->rows[row + 1] = static_cast<int>(entry + b.row_entries);
    for (size_t k : by_column) {
      const Columns& c = *b.cols[k];
      const int n_ambient = static_cast<int>(c.plus.rows());
      const Eigen::Map<const Eigen::RowVectorXd> a(ambient[k].data() + static_cast<size_t>(r) * n_ambient,
                                                   n_ambient);
      const Eigen::RowVectorXd t = a * c.plus;
      for (int j = 0; j < t.size(); ++j, ++entry) {
        jac->cols[entry] = c.first + j;
        jac->values[entry] = t[j];
      }
    }
  }
  return true;
}

// Residuals and Jacobian of `blocks` in the columns of `order` (each block evaluated on its own, on all
// cores, straight into the row-compressed matrix); false (nothing done) when a block has a robust loss.
bool EvaluateBlocks(ceres::Problem& problem,
                    const std::vector<ceres::ResidualBlockId>& blocks,
                    const std::vector<std::pair<double*, int>>& order,
                    int threads,
                    ceres::CRSMatrix* jacobian,
                    std::vector<double>* residuals) {
  for (ceres::ResidualBlockId b : blocks)
    if (problem.GetLossFunctionForResidualBlock(b)) return false;
  const std::map<const double*, Columns> columns = ColumnsOf(problem, order);
  int num_columns = 0;
  for (const auto& [p, tangent] : order) num_columns += tangent;
  // Rows and entries per block, then every block evaluated on its own (in parallel) into its rows.
  std::vector<BlockLayout> info(blocks.size());
  long num_rows = 0, num_entries = 0;
  for (size_t i = 0; i < blocks.size(); ++i) {
    BlockLayout& b = info[i];
    problem.GetParameterBlocksForResidualBlock(blocks[i], &b.params);
    for (double* p : b.params) {
      const auto it = columns.find(p);
      b.cols.push_back(it == columns.end() ? nullptr : &it->second);
      if (b.cols.back()) b.row_entries += static_cast<int>(b.cols.back()->plus.cols());
    }
    b.rows = problem.GetCostFunctionForResidualBlock(blocks[i])->num_residuals();
    b.first_row = num_rows, b.first_entry = num_entries;
    num_rows += b.rows;
    num_entries += static_cast<long>(b.rows) * b.row_entries;
  }
  jacobian->num_rows = static_cast<int>(num_rows);
  jacobian->num_cols = num_columns;
  jacobian->rows.assign(num_rows + 1, 0);
  jacobian->cols.assign(num_entries, 0);
  jacobian->values.assign(num_entries, 0.0);
  residuals->assign(num_rows, 0.0);
  std::atomic<bool> failed{false};
  ParallelFor(blocks.size(), threads, [&](size_t i) {
    if (!EvaluateInto(problem.GetCostFunctionForResidualBlock(blocks[i]), info[i], jacobian,
                      residuals->data()))
      failed = true;
  });
  CHECK(!failed) << "a residual block failed to evaluate";
  return true;
}

// First row of each block.
std::vector<int> FirstRows(ceres::Problem& problem, const std::vector<ceres::ResidualBlockId>& blocks) {
  std::vector<int> first;
  int row = 0;
  for (ceres::ResidualBlockId b : blocks) {
    first.push_back(row);
    row += problem.GetCostFunctionForResidualBlock(b)->num_residuals();
  }
  return first;
}

}  // namespace

std::vector<std::pair<double*, int>> NormalEquations::ColumnOrder() const {
  std::vector<std::pair<double*, int>> order;
  for (const CovarianceBlock& b : statics_) order.emplace_back(b.data, b.tangent);
  for (const std::vector<CovarianceBlock>& group : groups_)
    for (const CovarianceBlock& b : group) order.emplace_back(b.data, b.tangent);
  return order;
}

NormalEquations::Rows NormalEquations::RowsOf(BuiltProblem* other) const {
  Rows out;
  CHECK(
      EvaluateBlocks(*other->problem, other->blocks, ColumnOrder(), threads_, &out.jacobian, &out.residuals))
      << "rows under a robust loss";
  out.block_rows = FirstRows(*other->problem, other->blocks);
  return out;
}

void NormalEquations::Accumulate(ceres::Problem& problem, const std::vector<ceres::ResidualBlockId>& blocks) {
  for (size_t g = 0; g < groups_.size(); ++g)
    for (int i = 0; i < group_columns_[g]; ++i)
      col_group_.push_back(static_cast<int>(g)), col_local_.push_back(i);
  const std::vector<std::pair<double*, int>> order = ColumnOrder();
  const auto t0 = std::chrono::steady_clock::now();
  if (!EvaluateBlocks(problem, blocks, order, threads_, &jacobian_, &residuals_)) {
    // A robust loss: Ceres applies it (with its corrected Jacobian).
    ceres::Problem::EvaluateOptions eo;
    for (const auto& [p, tangent] : order) eo.parameter_blocks.push_back(p);
    eo.residual_blocks = blocks;
    eo.apply_loss_function = true;
    eo.num_threads = ThreadCount(threads_, blocks.size());
    double cost = 0;
    problem.Evaluate(eo, &cost, &residuals_, nullptr, &jacobian_);
  }
  VLOG(1) << "normal equations: evaluate "
          << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s";
  block_first_row_ = FirstRows(problem, blocks);
  A_ = Eigen::MatrixXd::Zero(ns_, ns_);
  for (size_t g = 0; g < groups_.size(); ++g)
    C_.push_back(Eigen::MatrixXd::Zero(group_columns_[g], group_columns_[g]));
  // Block by block: the rows of one residual block share their columns (contiguous in the compressed rows),
  // so J_b^T J_b is one small dense product, scattered once. The blocks go to a fixed number of parts, each
  // snapshot's blocks to one part (its C_g and B_g are that part's alone), each part with its own static
  // matrix, added up in part order: the same sums on any number of cores.
  const ceres::CRSMatrix& jac = jacobian_;
  auto block_end = [&](size_t b) { return b + 1 < blocks.size() ? block_first_row_[b + 1] : jac.num_rows; };
  auto group_of = [&](size_t b) {
    const int first = block_first_row_[b];
    if (block_end(b) == first) return -1;
    for (int i = jac.rows[first]; i < jac.rows[first + 1]; ++i)
      if (jac.cols[i] >= ns_) return col_group_[jac.cols[i] - ns_];
    return -1;
  };
  constexpr size_t kParts = 4;
  std::vector<std::vector<size_t>> part_blocks(kParts);
  eliminated_.assign(groups_.size(), {});
  for (size_t b = 0; b < blocks.size(); ++b) {
    const int g = group_of(b);
    part_blocks[(g < 0 ? b : static_cast<size_t>(g)) % kParts].push_back(b);
    if (g < 0) continue;
    const int first = block_first_row_[b];
    for (int i = jac.rows[first]; i < jac.rows[first + 1]; ++i)
      if (jac.cols[i] < ns_) eliminated_[g].touched.push_back(jac.cols[i]);
  }
  for (size_t g = 0; g < groups_.size(); ++g) {
    std::vector<int>& t = eliminated_[g].touched;
    std::sort(t.begin(), t.end());
    t.erase(std::unique(t.begin(), t.end()), t.end());
    eliminated_[g].B = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(t.size()), group_columns_[g]);
  }
  std::vector<Eigen::MatrixXd> part_A(kParts);
  ParallelFor(kParts, threads_, [&](size_t part) { AccumulatePart(part_blocks[part], &part_A[part]); });
  for (const Eigen::MatrixXd& A : part_A) A_ += A;
}

namespace {

// A static column's row among those a snapshot touches (ascending; it must be one of them).
int TouchedRow(const std::vector<int>& touched, int column) {
  const auto at = std::lower_bound(touched.begin(), touched.end(), column);
  CHECK(at != touched.end() && *at == column)
      << "static column " << column << " is not one its snapshot touches";
  return static_cast<int>(at - touched.begin());
}

}  // namespace

void NormalEquations::AccumulatePart(const std::vector<size_t>& blocks, Eigen::MatrixXd* static_part) {
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const ceres::CRSMatrix& jac = jacobian_;
  Eigen::MatrixXd& A = *static_part;
  A = Eigen::MatrixXd::Zero(ns_, ns_);
  std::vector<int> s_at, e_at;  // positions in the block's columns
  Eigen::MatrixXd JtJ;
  for (size_t b : blocks) {
    const int first = block_first_row_[b];
    const int end = b + 1 < block_first_row_.size() ? block_first_row_[b + 1] : jac.num_rows;
    if (end == first) continue;
    const int k = jac.rows[first + 1] - jac.rows[first];
    if (k == 0) continue;
    const Eigen::Map<const RowMajor> J(jac.values.data() + jac.rows[first], end - first, k);
    JtJ.noalias() = J.transpose() * J;
    const int* cols = jac.cols.data() + jac.rows[first];
    int g = -1;
    s_at.clear(), e_at.clear();
    for (int i = 0; i < k; ++i) {
      if (cols[i] < ns_) {
        s_at.push_back(i);
      } else {
        e_at.push_back(i);
        g = col_group_[cols[i] - ns_];
      }
    }
    for (int a : s_at)
      for (int c : s_at) A(cols[a], cols[c]) += JtJ(a, c);
    if (g < 0) continue;
    for (int a : e_at)
      for (int c : e_at) C_[g](col_local_[cols[a] - ns_], col_local_[cols[c] - ns_]) += JtJ(a, c);
    Eliminated& e = eliminated_[g];
    for (int a : s_at) {
      const int row = TouchedRow(e.touched, cols[a]);
      for (int c : e_at) e.B(row, col_local_[cols[c] - ns_]) += JtJ(a, c);
    }
  }
}

namespace {

// c^-1 through the eigenvalues of c scaled to a unit diagonal, where the smallest is at least `threshold` of
// the largest; false otherwise. Fixed-size for the common block sizes (a pose, two poses).
template <int N>
bool ScaledInverse(const Eigen::MatrixXd& c, double threshold, Eigen::MatrixXd* inverse) {
  using Matrix = Eigen::Matrix<double, N, N>;
  const Matrix m = c;
  const Eigen::Matrix<double, N, 1> d = m.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::SelfAdjointEigenSolver<Matrix> es(d.asDiagonal() * m * d.asDiagonal());
  const double lmax = std::max(es.eigenvalues().maxCoeff(), 1e-300);
  if (es.eigenvalues().minCoeff() < threshold * lmax) return false;
  *inverse =
      d.asDiagonal() *
      (es.eigenvectors() * es.eigenvalues().cwiseInverse().asDiagonal() * es.eigenvectors().transpose()) *
      d.asDiagonal();
  return true;
}

}  // namespace

void NormalEquations::Eliminate(double eigen_threshold) {
  S_ = A_;
  for (size_t g = 0; g < groups_.size(); ++g) {
    if (group_columns_[g] == 0) continue;
    // Scaled to a unit diagonal, so that a block whose parameters are known on different scales (a flange
    // held by its prior, seen closely by one camera) is judged by what is missing, not by the spread.
    Eliminated& e = eliminated_[g];
    const bool determined = group_columns_[g] == 6 ? ScaledInverse<6>(C_[g], eigen_threshold, &e.C_inv)
                            : group_columns_[g] == 12
                                ? ScaledInverse<12>(C_[g], eigen_threshold, &e.C_inv)
                                : ScaledInverse<Eigen::Dynamic>(C_[g], eigen_threshold, &e.C_inv);
    if (!determined) {
      for (const CovarianceBlock& b : groups_[g])
        unobservable_.push_back(b.label +
                                " is not determined by its observations (too few points in that snapshot)");
      e = Eliminated();
      continue;
    }
    const Eigen::MatrixXd update = e.B * e.C_inv * e.B.transpose();
    for (size_t i = 0; i < e.touched.size(); ++i)
      for (size_t j = 0; j < e.touched.size(); ++j) S_(e.touched[i], e.touched[j]) -= update(i, j);
  }
}

extern "C" {
// LAPACK's Cholesky factorisation and the inverse from it (Fortran interface; the trailing argument is the
// length of `uplo`, which gfortran passes and C implementations ignore).
void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info, size_t uplo_length);
void dpotri_(const char* uplo, const int* n, double* a, const int* lda, int* info, size_t uplo_length);
}

namespace {

// m^-1 for a symmetric positive-definite m through LAPACK, whose BLAS (ATLAS, which Debian's Ceres brings,
// or OpenBLAS where installed) inverts a large cell's 1320 static columns in 0.19 s (0.08 s) where Eigen's
// Cholesky solve of the identity takes 0.34 s; none where m is not positive definite.
std::optional<Eigen::MatrixXd> CholeskyInverse(const Eigen::MatrixXd& m) {
  Eigen::MatrixXd a = m;
  const int n = static_cast<int>(a.rows());
  int info = 0;
  dpotrf_("L", &n, a.data(), &n, &info, 1);
  if (info != 0) return std::nullopt;
  dpotri_("L", &n, a.data(), &n, &info, 1);
  if (info != 0) return std::nullopt;
  a.triangularView<Eigen::StrictlyUpper>() = a.transpose();
  return a;
}

}  // namespace

void NormalEquations::Invert(const CellProblem& cp, double eigen_threshold) {
  // Observability: eigenvalues of S scaled to a unit diagonal, smallest against largest. A bound from the
  // Cholesky inverse first, the eigenvalues alone where it cannot decide (several times cheaper than with the
  // vectors); the vectors only to describe what is not determined.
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
    if (const std::optional<Eigen::MatrixXd> cholesky_inverse = CholeskyInverse(scaled)) {
      const Eigen::MatrixXd& inverse = *cholesky_inverse;
      // Without the eigenvalues where a bound decides: lambda_max(S) <= ||S||_inf and 1 / lambda_min(S) =
      // lambda_max(S^-1) <= ||S^-1||_inf, so lambda_min / lambda_max >= 1 / (||S||_inf ||S^-1||_inf). Where
      // that passes the threshold, so do the eigenvalues; only a matrix it cannot clear pays for them.
      const double norm = scaled.cwiseAbs().rowwise().sum().maxCoeff(),
                   inverse_norm = inverse.cwiseAbs().rowwise().sum().maxCoeff();
      bool determined = std::isfinite(inverse_norm) && 1.0 / (norm * inverse_norm) >= eigen_threshold;
      if (!determined) {
        const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> values(scaled, Eigen::EigenvaluesOnly);
        const double lmax = std::max(values.eigenvalues().maxCoeff(), 1e-300);
        determined = values.eigenvalues().minCoeff() >= eigen_threshold * lmax;
      }
      VLOG(2) << "static information: " << ns_ << " columns, condition bound " << norm * inverse_norm
              << (determined ? ", determined" : ", not determined");
      if (determined) {
        sigma_ = dinv.asDiagonal() * inverse * dinv.asDiagonal();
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

const std::vector<double>& NormalEquations::Redundancy() const {
  std::call_once(redundancy_once_, [this] { redundancy_ = ComputeRedundancy(); });
  return redundancy_;
}

std::vector<double> NormalEquations::ComputeRedundancy() const {
  CHECK(observable()) << "redundancy numbers of an unobservable problem";
  // Per group: its covariance, and the cross covariance with the static columns it touches,
  // Sigma_se = -Sigma(touched, touched) B_g C_g^-1.
  std::vector<Eigen::MatrixXd> group_cov(groups_.size()), cross(groups_.size());
  for (size_t g = 0; g < groups_.size(); ++g) {
    const Eliminated& e = eliminated_[g];
    if (e.C_inv.size() == 0) continue;
    group_cov[g] = GroupCovariance(static_cast<int>(g));
    Eigen::MatrixXd sub(e.touched.size(), e.touched.size());
    for (size_t i = 0; i < e.touched.size(); ++i) {
      for (size_t j = 0; j < e.touched.size(); ++j) sub(i, j) = sigma_(e.touched[i], e.touched[j]);
    }
    cross[g] = -sub * e.B * e.C_inv;
  }
  // Block by block (the rows of a residual block share their columns): h_i = j_i^T Sigma_b j_i with Sigma_b
  // the covariance of the block's columns, on all cores.
  const ceres::CRSMatrix& jac = jacobian_;
  std::vector<double> out(jac.num_rows, 1.0);
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const size_t num_blocks = block_first_row_.size();
  // Blocks in chunks, each with its own buffers (most blocks are a few rows: allocations would dominate).
  constexpr size_t kChunk = 64;
  ParallelFor((num_blocks + kChunk - 1) / kChunk, threads_, [&](size_t chunk) {
    Eigen::MatrixXd sub, js;
    std::vector<char> is_static;
    std::vector<int> index, touched_row;
    for (size_t b = chunk * kChunk; b < std::min(num_blocks, (chunk + 1) * kChunk); ++b) {
      const int first = block_first_row_[b];
      const int end = b + 1 < num_blocks ? block_first_row_[b + 1] : jac.num_rows;
      if (end == first) continue;
      const int k = jac.rows[first + 1] - jac.rows[first];
      if (k == 0) continue;
      const Eigen::Map<const RowMajor> J(jac.values.data() + jac.rows[first], end - first, k);
      const int* cols = jac.cols.data() + jac.rows[first];
      int g = -1;
      for (int i = 0; i < k; ++i)
        if (cols[i] >= ns_) g = col_group_[cols[i] - ns_];
      const bool with_group = g >= 0 && group_cov[g].size() > 0;
      // Each column once: static (its index, and its row among the snapshot's touched columns) or the
      // snapshot's (its local index).
      is_static.resize(k), index.resize(k), touched_row.resize(k);
      for (int i = 0; i < k; ++i) {
        is_static[i] = cols[i] < ns_;
        index[i] = is_static[i] ? cols[i] : col_local_[cols[i] - ns_];
        touched_row[i] = is_static[i] && with_group ? TouchedRow(eliminated_[g].touched, cols[i]) : -1;
      }
      sub.resize(k, k);
      for (int i = 0; i < k; ++i)
        for (int j = 0; j < k; ++j) {
          if (is_static[i] && is_static[j])
            sub(i, j) = sigma_(index[i], index[j]);
          else if (!with_group)
            sub(i, j) = 0.0;
          else if (!is_static[i] && !is_static[j])
            sub(i, j) = group_cov[g](index[i], index[j]);
          else if (is_static[i])
            sub(i, j) = cross[g](touched_row[i], index[j]);
          else
            sub(i, j) = cross[g](touched_row[j], index[i]);
        }
      js.noalias() = J * sub;
      for (int r = first; r < end; ++r) out[r] = 1.0 - js.row(r - first).dot(J.row(r - first));
    }
  });
  return out;
}

void NormalEquations::Rebind(ParameterTable* values) {
  for (CovarianceBlock& b : statics_) b.data = values->data(b.block);
  for (std::vector<CovarianceBlock>& group : groups_)
    for (CovarianceBlock& b : group) b.data = values->data(b.block);
}

namespace {

// The rows `rows` of `m`, in that order.
Eigen::MatrixXd RowsAt(const Eigen::MatrixXd& m, const std::vector<int>& rows) {
  Eigen::MatrixXd out(rows.size(), m.cols());
  if (m.cols() == 0) return out;  // (a row of no columns would offset a null pointer)
  for (size_t a = 0; a < rows.size(); ++a) out.row(a) = m.row(rows[a]);
  return out;
}

// w L with L L^T = m, m symmetric positive semi-definite: L its Cholesky factor (a triangular product, half
// the flops of a dense one), or where that fails (a direction of no variance) from its eigenvalues, negative
// ones taken as 0.
Eigen::MatrixXd TimesSquareRoot(const Eigen::MatrixXd& w, const Eigen::MatrixXd& m) {
  Eigen::MatrixXd out;
  // (Eigen's triangular product divides by a zero size: no static columns, nothing to multiply.)
  if (m.size() == 0) return Eigen::MatrixXd::Zero(w.rows(), 0);
  const Eigen::LLT<Eigen::MatrixXd> llt(m);
  if (llt.info() == Eigen::Success) {
    out.noalias() = w * llt.matrixL();
    return out;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m);
  out.noalias() = w * (es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal());
  return out;
}

}  // namespace

NormalEquations::ReducedRows NormalEquations::ReduceRows() const {
  const int rows = jacobian_.num_rows;
  ReducedRows rr;
  rr.W = Eigen::MatrixXd::Zero(rows, ns_);
  rr.rows_of_snapshot.resize(groups_.size());
  rr.C.resize(groups_.size());
  for (int r = 0; r < rows; ++r) {
    int g = -1;
    for (int i = jacobian_.rows[r]; i < jacobian_.rows[r + 1]; ++i) {
      const int c = jacobian_.cols[i];
      if (c < ns_)
        rr.W(r, c) = jacobian_.values[i];
      else
        g = col_group_[c - ns_];
    }
    if (g >= 0) rr.rows_of_snapshot[g].push_back(r);
  }
  // Per snapshot: its rows' parts on its own columns, and w_i of its rows.
  ParallelFor(groups_.size(), threads_, [&](size_t g) {
    const std::vector<int>& in = rr.rows_of_snapshot[g];
    if (in.empty()) return;
    const Eliminated& e = eliminated_[g];
    rr.C[g] = Eigen::MatrixXd::Zero(in.size(), group_columns_[g]);
    for (size_t a = 0; a < in.size(); ++a)
      for (int i = jacobian_.rows[in[a]]; i < jacobian_.rows[in[a] + 1]; ++i)
        if (jacobian_.cols[i] >= ns_) rr.C[g](a, col_local_[jacobian_.cols[i] - ns_]) = jacobian_.values[i];
    const Eigen::MatrixXd reduced = rr.C[g] * (e.B * e.C_inv).transpose();  // rows x touched
    for (size_t a = 0; a < in.size(); ++a)
      for (size_t t = 0; t < e.touched.size(); ++t) rr.W(in[a], e.touched[t]) -= reduced(a, t);
  });
  return rr;
}

std::optional<Eigen::MatrixXd> NormalEquations::HelmertMatrix(const std::vector<int>& row_group,
                                                              int num_groups,
                                                              int max_parameters) const {
  if (jacobian_.num_cols > max_parameters || !observable()) return std::nullopt;
  const int rows = jacobian_.num_rows;
  CHECK_EQ(static_cast<int>(row_group.size()), rows);
  for (int k : row_group) CHECK_LT(k, num_groups);
  // In the Schur structure, with w_i = s_i - B_g C_g^-1 c_i the reduced static Jacobian of row i (s_i its
  // static part, c_i its part on snapshot g's columns): G = J Sigma J^T has G_ij = w_i^T Sigma_s w_j + (for
  // two rows of one snapshot) c_i^T C_g^-1 c_j. R_ij^2 = delta_ij (1 - 2 G_ii) + G_ij^2. The first term of
  // G has rank ns: with Sigma_s = L L^T and v_i = L^T w_i, it is v_i^T v_j, and its squares over rows of
  // groups k and l sum to <N_k, N_l> (Frobenius), N_k = sum_{i in k} v_i v_i^T; the pairs within one
  // snapshot are corrected to the whole G_ij. Linear in the snapshots: never the n x n inverse, nor a rows x
  // rows matrix.
  const auto row_cols = [&](int r) { return jacobian_.rows[r + 1] - jacobian_.rows[r]; };
  // References, not structured bindings: the lambdas below capture them.
  const ReducedRows reduced = ReduceRows();
  const std::vector<std::vector<int>>& rows_of_snapshot = reduced.rows_of_snapshot;
  const std::vector<Eigen::MatrixXd>& C = reduced.C;
  const Eigen::MatrixXd V = TimesSquareRoot(reduced.W, sigma_);
  Eigen::VectorXd g_ii = V.rowwise().squaredNorm();
  // The pairs within each snapshot: (P + Q)_ij^2 - P_ij^2 per pair of groups, and Q's diagonal.
  std::vector<Eigen::MatrixXd> within(groups_.size());
  ParallelFor(groups_.size(), threads_, [&](size_t g) {
    const std::vector<int>& in = rows_of_snapshot[g];
    if (in.empty()) return;
    const Eigen::MatrixXd v = RowsAt(V, in);
    const Eigen::MatrixXd P = v * v.transpose(), Q = C[g] * eliminated_[g].C_inv * C[g].transpose();
    within[g] = Eigen::MatrixXd::Zero(num_groups, num_groups);
    for (size_t a = 0; a < in.size(); ++a) {
      g_ii[in[a]] += Q(a, a);  // rows of different snapshots are written apart
      const int k = row_group[in[a]];
      if (k < 0) continue;
      for (size_t b = 0; b < in.size(); ++b)
        if (const int l = row_group[in[b]]; l >= 0)
          within[g](k, l) += (P(a, b) + Q(a, b)) * (P(a, b) + Q(a, b)) - P(a, b) * P(a, b);
    }
  });
  std::vector<Eigen::MatrixXd> N(num_groups);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(num_groups, num_groups);
  std::vector<std::vector<int>> rows_of_group(num_groups);
  for (int r = 0; r < rows; ++r)
    if (row_group[r] >= 0 && row_cols(r) > 0) rows_of_group[row_group[r]].push_back(r);
  for (int r = 0; r < rows; ++r)
    if (row_group[r] >= 0) H(row_group[r], row_group[r]) += 1.0 - 2.0 * g_ii[r];
  ParallelFor(num_groups, threads_, [&](size_t k) {
    const std::vector<int>& in = rows_of_group[k];
    if (in.empty() || ns_ == 0) return;  // no static columns: no N_k
    const Eigen::MatrixXd v = RowsAt(V, in);
    N[k] = Eigen::MatrixXd::Zero(ns_, ns_);
    N[k].selfadjointView<Eigen::Lower>().rankUpdate(v.transpose());
    N[k].triangularView<Eigen::StrictlyUpper>() = N[k].transpose();
  });
  for (int k = 0; k < num_groups; ++k)
    for (int l = k; l < num_groups && N[k].size() > 0; ++l) {
      if (N[l].size() == 0) continue;
      H(k, l) += (N[k].array() * N[l].array()).sum();
      H(l, k) = H(k, l);
    }
  for (const Eigen::MatrixXd& m : within)
    if (m.size() > 0) H += m;
  return H;
}

}  // namespace cellcal
