// The Gauss-Newton step for a given gradient (normal_equations.h), through the same elimination of the
// per-snapshot blocks as the covariance, and the pose changes it makes: a file of its own beside
// normal_equations.cc.
#include <glog/logging.h>

#include "solver/normal_equations.h"

namespace cellcal {

Eigen::VectorXd NormalEquations::StaticStep(const Eigen::VectorXd& gradient) const {
  CHECK(observable()) << "a step in an unobservable problem";
  CHECK_EQ(gradient.size(), jacobian_.num_cols);
  // The reduced gradient g_s - sum_g B_g C_g^-1 g_g, then -Sigma times it.
  Eigen::VectorXd reduced = gradient.head(ns_);
  int offset = ns_;
  for (size_t g = 0; g < groups_.size(); ++g) {
    const Eliminated& e = eliminated_[g];
    const int n = group_columns_[g];
    if (n > 0 && e.C_inv.size() > 0) {
      const Eigen::VectorXd k = e.B * (e.C_inv * gradient.segment(offset, n));
      for (size_t i = 0; i < e.touched.size(); ++i) reduced[e.touched[i]] -= k[i];
    }
    offset += n;
  }
  return -(sigma_ * reduced);
}

Eigen::VectorXd NormalEquations::Step(const Eigen::VectorXd& gradient) const {
  // The static part, then each snapshot's from C_g x_g = -(g_g + B_g^T x_s).
  Eigen::VectorXd step = Eigen::VectorXd::Zero(gradient.size());
  step.head(ns_) = StaticStep(gradient);
  int offset = ns_;
  for (size_t g = 0; g < groups_.size(); ++g) {
    const Eliminated& e = eliminated_[g];
    const int n = group_columns_[g];
    if (n > 0) {
      Eigen::VectorXd rhs = gradient.segment(offset, n);
      for (size_t i = 0; i < e.touched.size(); ++i) rhs += e.B.row(i).transpose() * step[e.touched[i]];
      step.segment(offset, n) = -(e.C_inv * rhs);
    }
    offset += n;
  }
  return step;
}

std::vector<std::pair<FrameId, Vector6d>> NormalEquations::PoseChanges(const Eigen::VectorXd& step) const {
  CHECK_EQ(step.size(), jacobian_.num_cols);
  std::vector<std::pair<FrameId, Vector6d>> out;
  for (const CovarianceBlock& b : statics_)
    if (b.pose) out.emplace_back(b.frame, b.to_report * step.segment(b.column, b.tangent));
  int offset = ns_;
  for (size_t g = 0; g < groups_.size(); ++g) {
    for (const CovarianceBlock& b : groups_[g])
      if (b.pose) out.emplace_back(b.frame, b.to_report * step.segment(offset + b.column, b.tangent));
    offset += group_columns_[g];
  }
  return out;
}

}  // namespace cellcal
