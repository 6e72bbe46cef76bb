// Tests of the clock-offset estimate (solver/localise/time_offset.h) on cost functions whose minimum is
// known: a quadratic found with its sigma, a flat cost and a minimum at the edge of the range refused.
#include "solver/localise/time_offset.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace cellcal {
namespace {

TEST(TimeOffset, FindsTheMinimumAndRefusesAFlatCost) {
  // A quadratic chi-square around 0.0137 s over 20 instants with curvature 1e5 per s^2 per instant.
  const TimeOffsetEstimate e = EstimateTimeOffset(
      [](double t, long* n) {
        *n = 20;
        return 20 * (1.0 + 1e5 * (t - 0.0137) * (t - 0.0137));
      },
      0.0, 1.0 / 30);
  ASSERT_TRUE(e.found) << e.message;
  EXPECT_NEAR(e.offset_s, 0.0137, 1e-6);
  EXPECT_NEAR(e.sigma_s, std::sqrt(2.0 / (20 * 2e5)), 1e-6);
  const TimeOffsetEstimate flat = EstimateTimeOffset(
      [](double, long* n) {
        *n = 20;
        return 20.0;
      },
      0.0, 1.0 / 30);
  EXPECT_FALSE(flat.found);
  const TimeOffsetEstimate edge = EstimateTimeOffset(
      [](double t, long* n) {
        *n = 20;
        return 20 * (1.0 + (t - 3.0) * (t - 3.0));
      },
      0.0, 1.0 / 30);
  EXPECT_FALSE(edge.found);
  EXPECT_NE(edge.message.find("edge"), std::string::npos);
}

}  // namespace
}  // namespace cellcal
