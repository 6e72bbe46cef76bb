// The Gauss-Newton step of the static columns for a given gradient (normal_equations.h), through the same
// elimination of the per-snapshot blocks as the covariance: a file of its own beside normal_equations.cc.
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

}  // namespace cellcal
