// A check shared by the tests of the normal equations a solve keeps at its answer (covariance_test.cc,
// subsample_test.cc): the covariance from them against the one built afresh from the result.
#pragma once

#include <gtest/gtest.h>

#include <utility>

#include "solver/covariance.h"

namespace cellcal::test {

// Every block of the covariance from `r`'s kept normal equations (taken from it) within `tolerance` of the
// one built afresh from the result, in the fresh one's sigmas.
inline void ExpectKeptCovarianceIsFresh(SolveResult* r, double tolerance) {
  ASSERT_NE(r->normal_equations, nullptr);
  const CovarianceReport fresh = ComputeCovariance(*r, CovarianceOptions());
  const CovarianceReport taken = ComputeCovariance(*r, CovarianceOptions(), std::move(r->normal_equations));
  ASSERT_TRUE(fresh.observable && taken.observable);
  ASSERT_EQ(fresh.blocks.size(), taken.blocks.size());
  for (size_t i = 0; i < fresh.blocks.size(); ++i) {
    const Eigen::MatrixXd& a = fresh.blocks[i].covariance;
    const Eigen::VectorXd s = a.diagonal().cwiseSqrt().cwiseInverse();
    EXPECT_LT((s.asDiagonal() * (taken.blocks[i].covariance - a) * s.asDiagonal()).cwiseAbs().maxCoeff(),
              tolerance)
        << fresh.blocks[i].name;
  }
}

}  // namespace cellcal::test
