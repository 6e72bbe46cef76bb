// The Monte Carlo study: a short run in the default test set (the statistics are sane and the chi-square
// interval is right), and the 200-trial acceptance study on four scenarios, labelled "slow" (run with
// `ctest -L slow`; its numbers are in docs/uncertainty.md).
#include "solver/montecarlo.h"

#include <gtest/gtest.h>

namespace cellcal {
namespace {

TEST(ChiSquare, QuantilesMatchTables) {
  // chi2 quantiles for k = 60 (tables: 40.482 and 83.298) and k = 1200.
  EXPECT_NEAR(ChiSquareQuantile(0.025, 60), 40.482, 0.05);
  EXPECT_NEAR(ChiSquareQuantile(0.975, 60), 83.298, 0.05);
  EXPECT_NEAR(ChiSquareQuantile(0.975, 1200) / 1200, 1.0812, 0.0005);
}

TEST(MonteCarlo, ShortRunIsConsistent) {
  MonteCarloOptions opt;
  opt.scenario = "eye_in_hand";
  opt.trials = 30;
  const MonteCarloResult r = RunMonteCarlo(opt);
  EXPECT_EQ(r.failed, 0);
  ASSERT_TRUE(r.kinds.count("hand_eye"));
  for (const auto& [kind, s] : r.kinds) {
    EXPECT_EQ(s.samples, 30) << kind;
    // Wide bounds: 30 trials only; the acceptance study below is the real test.
    EXPECT_GT(s.anees_per_dof, 0.6) << kind;
    EXPECT_LT(s.anees_per_dof, 1.5) << kind;
    EXPECT_LT(s.anees_low, 1.0);
    EXPECT_GT(s.anees_high, 1.0);
    EXPECT_NEAR(s.rmse_translation_mm / s.crlb_translation_mm, 1.0, 0.35) << kind;
  }
}

class Acceptance : public ::testing::TestWithParam<std::string> {};

TEST_P(Acceptance, TwoHundredTrialsMatchTheCovarianceAndTheBound) {
  MonteCarloOptions opt;
  opt.scenario = GetParam();
  opt.trials = 200;
  const MonteCarloResult r = RunMonteCarlo(opt);
  EXPECT_EQ(r.failed, 0);
  for (const auto& [kind, s] : r.kinds) {
    EXPECT_GE(s.anees_per_dof, s.anees_low) << kind;
    EXPECT_LE(s.anees_per_dof, s.anees_high) << kind;
    if (kind == "object" || kind == "hand_eye" || kind == "camera") {
      EXPECT_LE(s.rmse_translation_mm / s.crlb_translation_mm, 1.08) << kind;
      EXPECT_LE(s.rmse_rotation_deg / s.crlb_rotation_deg, 1.08) << kind;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Slow,
                         Acceptance,
                         ::testing::Values("paper_cell", "eye_in_hand", "eye_to_hand", "multi_camera"));

}  // namespace
}  // namespace cellcal
