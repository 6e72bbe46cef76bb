// The normal equations of a built problem at its current values, in the structure the cell gives them: J^T J
// accumulated block by block over the static blocks (cameras, targets, objects, intrinsics) and the
// per-snapshot blocks (flange and board poses), the per-snapshot blocks eliminated by their Schur complement,
// observability from the eigenvalues of that complement, the inverse (the unscaled covariance, in the tangent
// spaces), and the redundancy number of every residual row, r_i = 1 - j_i^T (J^T J)^-1 j_i (whitened), which
// the variance components and the verdict use. Scales to a million observations: no general sparse product.
#pragma once

#include <ceres/crs_matrix.h>
#include <ceres/problem.h>

#include <Eigen/Core>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "problems/geometry.h"
#include "solver/observability.h"
#include "solver/problem_builder.h"

namespace cellcal {

class NormalEquations {
 public:
  // Evaluates the problem (residuals and Jacobian, robust losses applied as the built problem has them).
  // `threads`: 0 for every core.
  NormalEquations(const CellProblem& problem,
                  BuiltProblem* built,
                  ParameterTable* values,
                  double eigen_threshold,
                  int threads = 0);

  // Points the blocks at `values` (a copy of the table these were built on, e.g. a result's).
  void Rebind(ParameterTable* values);

  bool observable() const { return unobservable_.empty(); }
  // What is not determined, and why, in words.
  const std::vector<std::string>& unobservable() const { return unobservable_; }

  // The free parameter blocks: static ones in column order, per-snapshot ones per snapshot.
  const std::vector<CovarianceBlock>& statics() const { return statics_; }
  const std::vector<std::vector<CovarianceBlock>>& groups() const { return groups_; }
  int static_columns() const { return ns_; }

  // The static blocks' information with the per-snapshot blocks eliminated (their Schur complement).
  const Eigen::MatrixXd& StaticInformation() const { return S_; }
  // Unscaled covariance of the static blocks in their tangent spaces (requires observable()).
  const Eigen::MatrixXd& StaticCovariance() const { return sigma_; }
  // Unscaled covariance of snapshot g's blocks in their tangent spaces, given the static one.
  Eigen::MatrixXd GroupCovariance(int g) const;

  // The static columns' Gauss-Newton step -(J^T J)^-1 g for a gradient `g` over every column (static, then
  // per snapshot as jacobian()), the per-snapshot blocks re-estimated along (unscaled; requires
  // observable()).
  Eigen::VectorXd StaticStep(const Eigen::VectorXd& gradient) const;
  // The whole step -(J^T J)^-1 g, every column (requires observable()).
  Eigen::VectorXd Step(const Eigen::VectorXd& gradient) const;
  // What a step over every column does to each estimated pose: [rotation rad; translation m] in the
  // covariance's tangent (TangentError's), static frames first.
  std::vector<std::pair<FrameId, Vector6d>> PoseChanges(const Eigen::VectorXd& step) const;
  // Per residual row, in the order of built->blocks: the whitened residual and its redundancy number.
  const std::vector<double>& residuals() const { return residuals_; }
  // Computed once (the variance step asks again for the Helmert matrix's sigmas).
  const std::vector<double>& Redundancy() const;
  // First row of each residual block.
  const std::vector<int>& block_rows() const { return block_first_row_; }

  // For problems of at most `max_parameters` free tangent dimensions: the Helmert matrix of the row groups,
  // H_kl = sum over rows i in group k and j in group l of R_ij^2 with R = I - J (J^T J)^-1 J^T (whitened),
  // from which the variance components' own covariance is 2 H^-1 (Koch), and whose diagonal is the exact
  // information of Fisher scoring on a group's factor. `row_group` gives each row's group (-1: none). Costs
  // one dense inverse, n^2 memory per group and n flops per Jacobian entry.
  std::optional<Eigen::MatrixXd> HelmertMatrix(const std::vector<int>& row_group,
                                               int num_groups,
                                               int max_parameters) const;
  // The whitened Jacobian in the tangent spaces (rows as residuals(), columns static then per snapshot).
  const ceres::CRSMatrix& jacobian() const { return jacobian_; }

  // The rows of another problem over the same table (rebound here), e.g. of the points a solve dropped, in
  // these columns: its whitened residuals, Jacobian and each block's first row. A block these equations do
  // not hold free contributes no entries. The problem must have no robust loss.
  struct Rows {
    ceres::CRSMatrix jacobian;
    std::vector<double> residuals;
    std::vector<int> block_rows;
  };
  Rows RowsOf(BuiltProblem* other) const;

 private:
  struct Eliminated {
    Eigen::MatrixXd C_inv, B;  // C_g^-1, and B_g on the static columns it touches (ascending)
    std::vector<int> touched;
  };
  void Accumulate(ceres::Problem& problem, const std::vector<ceres::ResidualBlockId>& blocks);
  // J^T J of `blocks` (each snapshot's blocks in one part only): the static part into `static_part`, C_g and
  // B_g of their snapshots in place.
  void AccumulatePart(const std::vector<size_t>& blocks, Eigen::MatrixXd* static_part);
  // The free blocks in column order, each with its tangent size.
  std::vector<std::pair<double*, int>> ColumnOrder() const;
  void Eliminate(double eigen_threshold);
  // Every row's reduced static Jacobian w_i = s_i - B_g C_g^-1 c_i (rows x static columns), the rows of each
  // snapshot, and their parts c_i on its columns (the Helmert matrix's pieces).
  struct ReducedRows {
    Eigen::MatrixXd W;
    std::vector<std::vector<int>> rows_of_snapshot;
    std::vector<Eigen::MatrixXd> C;
  };
  ReducedRows ReduceRows() const;
  void Invert(const CellProblem& problem, double eigen_threshold);
  std::vector<double> ComputeRedundancy() const;

  int threads_ = 0;
  std::vector<CovarianceBlock> statics_;
  std::vector<std::vector<CovarianceBlock>> groups_;
  int ns_ = 0;
  std::vector<int> group_columns_;
  std::vector<int> col_group_, col_local_;  // per column after the static ones
  // J^T J by blocks: A (static x static), C_g (group x group), and B_g with the static columns it touches in
  // eliminated_ (accumulated there, then C_g^-1 beside them; nothing for a group not determined).
  Eigen::MatrixXd A_;
  std::vector<Eigen::MatrixXd> C_;
  std::vector<Eliminated> eliminated_;
  Eigen::MatrixXd S_, sigma_;
  std::vector<std::string> unobservable_;
  ceres::CRSMatrix jacobian_;
  std::vector<double> residuals_;
  std::vector<int> block_first_row_;
  mutable std::once_flag redundancy_once_;
  mutable std::vector<double> redundancy_;
};

}  // namespace cellcal
