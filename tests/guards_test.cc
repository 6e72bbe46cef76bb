// The guards that run whatever the flags: a problem the data do not determine (pure translations, rotations
// about one axis, one snapshot) is refused with exit 3 and the reason under the default flags; a cell with a
// fifth of its observations wrong either comes back with them named and within 5 sigma of the truth, or is
// refused (exit 4): never confidently wrong.
#include <gtest/gtest.h>

#include <cmath>

#include "io/dataset_io.h"
#include "problems/errors.h"
#include "problems/simulation/simulator.h"
#include "solver/bundle_adjustment.h"
#include "solver/covariance.h"
#include "test_util.h"

namespace cellcal {
namespace {

struct Degenerate {
  std::string motion;
  std::string words;  // the reason must say this
};
void PrintTo(const Degenerate& d, std::ostream* os) { *os << d.motion; }

class DegenerateMotion : public ::testing::TestWithParam<Degenerate> {};

TEST_P(DegenerateMotion, RefusedWithDefaultFlags) {
  test::TempDir tmp;
  const std::string ds = tmp / "ds";
  // Realistic pixels (0.3 px) and robot poses with their declared noise of 0.1 mm / 0.01 deg left out: the
  // refusal must not depend on an exact robot.
  WriteDataset(ds, test::EyeInHandWithMotions(GetParam().motion, 0.3), nullptr);
  const auto r = test::RunCellcal("solve --quiet --dataset=" + ds + " --out=" + (tmp / "r.yaml"));
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_NE(r.err.find("the hand-eye transform of camera/arm is not determined"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(GetParam().words), std::string::npos) << r.err;
  // The hand-eye is the unobservable one; the flange poses are determined by the robot.
  EXPECT_EQ(r.err.find("flange@"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "r.yaml"));
}

INSTANTIATE_TEST_SUITE_P(Guards,
                         DegenerateMotion,
                         ::testing::Values(Degenerate{"translation", "only translated"},
                                           Degenerate{"one_axis", "about one axis"}),
                         [](const ::testing::TestParamInfo<Degenerate>& i) { return i.param.motion; });

// One snapshot determines no hand-eye and no fixed camera seeing the flange: exit 3, the count named.
TEST(Guards, OneSnapshotIsRefused) {
  for (const std::string scenario : {"eye_in_hand", "eye_to_hand", "paper_cell"}) {
    test::TempDir tmp;
    const std::string ds = tmp / "ds";
    ASSERT_EQ(test::RunCellcal("simulate --scenario=" + scenario + " --snapshots=1 --out=" + ds).exit_code,
              0);
    const auto r = test::RunCellcal("solve --quiet --dataset=" + ds + " --out=" + (tmp / "r.yaml"));
    EXPECT_EQ(r.exit_code, 3) << scenario << "\n" << r.out << r.err;
    EXPECT_TRUE(r.err.find("single snapshot") != std::string::npos ||
                r.err.find("1 usable snapshot") != std::string::npos)
        << scenario << "\n"
        << r.err;
    EXPECT_EQ(r.err.find("not connected"), std::string::npos) << scenario << "\n" << r.err;
  }
}

// A fifth of the observations wrong (wrong pixels and swapped marker ids), over 20 seeds of the paper's
// cell: each solve either names the outliers and lands within 5 sigma of the truth on every axis of every
// frame, or refuses.
TEST(Guards, TwentyPercentOutliersNeverConfidentlyWrong) {
  int solved = 0, refused = 0;
  double worst = 0;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    SimulationOverrides ov;
    ov.outliers = 0.2;
    const Simulation sim = Simulate("paper_cell", seed, ov);
    SolveOptions opt;
    opt.threads = 2;
    SolveResult r;
    try {
      r = SolveBundleAdjustment(sim.dataset, opt);
    } catch (const NotUsableError& e) {
      ++refused;
      continue;
    } catch (const UnsolvableError& e) {
      // Refused with the reason (exit 3): a camera whose every point was dropped is not determined. Seen in
      // the clang build, whose last bits differ.
      ++refused;
      continue;
    }
    ASSERT_TRUE(r.usable) << "seed " << seed;
    ++solved;
    EXPECT_GT(r.dropped_observations.size(), 0.1 * sim.dataset.observations.size()) << "seed " << seed;
    const CovarianceReport cov = ComputeCovariance(r, CovarianceOptions());
    ASSERT_TRUE(cov.observable) << "seed " << seed;
    const std::vector<Pose> truth = r.problem->PosesFrom(sim.truth.frames);
    for (const BlockCovariance& b : cov.blocks) {
      const Vector6d e = TangentError(truth[b.frame.index()], r.poses[b.frame.index()]);
      for (int i = 0; i < 6; ++i) {
        const double z = std::abs(e[i]) / std::sqrt(b.covariance(i, i));
        worst = std::max(worst, z);
        EXPECT_LT(z, 5.0) << "seed " << seed << " " << r.problem->frame(b.frame).name << " axis " << i;
      }
    }
  }
  std::printf("20 %% outliers: %d solved, %d refused; worst error %.2f sigma\n", solved, refused, worst);
  EXPECT_GT(solved, 10);  // a fifth wrong is recoverable: most seeds should solve
}

}  // namespace
}  // namespace cellcal
