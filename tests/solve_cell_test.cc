// Tests of the solve of `cellcal solve` as one library call (solver/solve_cell.h) and of the covariance's
// inflation by the cross-validation (solver/covariance_scaling.h): the factor applies only when asked and
// above 1, covariances scale by its square, the result's frames carry the covariance reported, and the
// inflated solve differs from the plain one by exactly the factor.
#include "solver/solve_cell.h"

#include <gtest/gtest.h>

#include "problems/simulation/simulator.h"
#include "solver/covariance_scaling.h"

namespace cellcal {
namespace {

TEST(CovarianceScaling, InflationOnlyWhenAskedApplicableAndAboveOne) {
  CrossValidationResult cv;
  cv.points = 10;
  cv.calibration_factor = 1.7;
  EXPECT_EQ(CovarianceInflation(&cv, /*inflate=*/true), 1.7);
  EXPECT_EQ(CovarianceInflation(&cv, /*inflate=*/false), 1.0);
  EXPECT_EQ(CovarianceInflation(nullptr, true), 1.0);
  cv.calibration_factor = 0.8;  // sigmas too large already: never shrunk
  EXPECT_EQ(CovarianceInflation(&cv, true), 1.0);
  cv.calibration_factor = 2.0;
  cv.points = 0;  // nothing predicted
  EXPECT_EQ(CovarianceInflation(&cv, true), 1.0);
}

TEST(CovarianceScaling, CovariancesScaleByTheSquareOfTheFactor) {
  CovarianceReport cov;
  cov.static_covariance = Eigen::MatrixXd::Identity(6, 6);
  BlockCovariance b;
  b.covariance = 2 * Matrix6d::Identity();
  b.from_intrinsics = Matrix6d::Identity();
  cov.blocks = {b, b};
  InflateCovariance(3.0, &cov);
  EXPECT_TRUE(cov.static_covariance == 9 * Eigen::MatrixXd::Identity(6, 6));
  for (const BlockCovariance& s : cov.blocks) {
    EXPECT_TRUE(s.covariance == 18 * Matrix6d::Identity());
    EXPECT_TRUE(s.from_intrinsics == Matrix6d::Identity());  // the intrinsics' share is reported as computed
  }
}

class SolveCellTest : public ::testing::Test {
 protected:
  // The paper cell with every camera's pixel noise declared several times too small: held-out points then
  // miss by more than the sigmas say, and the calibration factor is well above 1.
  static std::shared_ptr<const CellProblem> Problem() {
    Dataset d = Simulate("paper_cell", 3, SimulationOverrides()).dataset;
    for (Camera& c : d.cell.cameras) c.pixel_noise_px = 0.1;
    return CellProblem::Make(d);
  }
  static CellSolveOptions Options(bool inflate) {
    CellSolveOptions opt;
    opt.solve.progress = false;
    opt.solve.threads = 1;  // two solves that must agree to rounding: Ceres sums in the threads' order
    opt.solve.noise = SolveOptions::Noise::kDeclared;
    opt.solve.outlier_sigma = 0;  // the small declared noise would make every point an outlier
    opt.covariance_options.noise_known = true;
    opt.cross_validation = CrossValidationOptions();
    opt.cross_validation->folds = 3;
    opt.cross_validation->threads = 1;
    opt.inflate_covariance = inflate;
    return opt;
  }
};

TEST_F(SolveCellTest, FramesCarryTheReportedCovarianceAndInflationScalesIt) {
  const auto problem = Problem();
  const CellSolution plain = SolveCell(problem, Options(false));
  const CellSolution inflated = SolveCell(problem, Options(true));
  ASSERT_TRUE(plain.covariance && inflated.covariance && plain.cross_validation);
  EXPECT_EQ(plain.covariance_inflation, 1.0);
  const double f = CovarianceInflation(&*plain.cross_validation, true);
  EXPECT_GT(f, 1.5);
  // Two solves on one thread each: the same to rounding.
  EXPECT_NEAR(inflated.covariance_inflation, f, 1e-9 * f);
  int carried = 0;
  for (int i = 0; i < problem->num_frames(); ++i) {
    const BlockCovariance* p = plain.covariance->Find(FrameId(i));
    const BlockCovariance* q = inflated.covariance->Find(FrameId(i));
    if (!p) continue;
    ASSERT_TRUE(q);
    ASSERT_TRUE(plain.result.frames.frames[i].covariance && inflated.result.frames.frames[i].covariance);
    EXPECT_TRUE(*plain.result.frames.frames[i].covariance == p->covariance);
    EXPECT_TRUE(*inflated.result.frames.frames[i].covariance == q->covariance);
    EXPECT_LT((q->covariance - f * f * p->covariance).norm(), 1e-9 * p->covariance.norm());
    ++carried;
  }
  EXPECT_GT(carried, 5);
  EXPECT_FALSE(plain.points.empty());
}

TEST_F(SolveCellTest, WithoutCovarianceNothingIsPropagated) {
  CellSolveOptions opt = Options(false);
  opt.covariance = false;
  opt.cross_validation.reset();
  const CellSolution s = SolveCell(Problem(), opt);
  EXPECT_FALSE(s.covariance);
  EXPECT_TRUE(s.points.empty());
  EXPECT_FALSE(s.cross_validation);
  EXPECT_TRUE(s.result.usable);
}

}  // namespace
}  // namespace cellcal
