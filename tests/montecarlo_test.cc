// The Monte Carlo study: short runs in the default test set (the statistics are sane, the chi-square interval
// is right, a noise declared ten times wrong is learned back), and the long studies labelled "slow" (run with
// `ctest -L slow`; their numbers are in docs/uncertainty.md): the 200-trial acceptance study on four
// scenarios, 100 trials of eye_in_hand_planar with the noise learned, the model-error scenarios' verdicts,
// the image path (rendered images, detected), and the wrongly declared noise on the paper's cell.
#include "solver/montecarlo.h"

#include <gtest/gtest.h>

#include "detect/rendered.h"
#include "problems/statistics.h"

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

// With verdicts: every replica of a wrong lens declared exact rated "not trustworthy" (none left to use), and
// the right rig's replicas rated otherwise, their frames counted among those a user would keep.
TEST(MonteCarlo, VerdictsAreCountedAndTheTrustedKindsKept) {
  MonteCarloOptions opt;
  opt.scenario = "multi_camera_focal";
  opt.trials = 4;
  opt.noise = SolveOptions::Noise::kEstimate;
  opt.verdicts = true;
  const MonteCarloResult wrong = RunMonteCarlo(opt);
  EXPECT_EQ(wrong.failed, 0);
  EXPECT_EQ(wrong.verdicts.count("not trustworthy") ? wrong.verdicts.at("not trustworthy") : 0, 4);
  EXPECT_TRUE(wrong.kinds_trusted.empty());
  EXPECT_GT(wrong.kinds.at("camera").anees_per_dof, 20) << "the frames themselves are far off";
  opt.scenario = "multi_camera";
  const MonteCarloResult right = RunMonteCarlo(opt);
  EXPECT_EQ(right.verdicts.count("not trustworthy"), 0u);
  int rated = 0;
  for (const auto& [rating, n] : right.verdicts) rated += n;
  EXPECT_EQ(rated, 4);
  ASSERT_TRUE(right.kinds_trusted.count("camera"));
  EXPECT_EQ(right.kinds_trusted.at("camera").samples, 12);  // 3 free cameras x 4 trials
  opt.verdicts = false;
  EXPECT_TRUE(RunMonteCarlo(opt).verdicts.empty());
}

// The model-error scenarios (issue 23), 100 trials each with the noise learned, as `cellcal solve` solves
// them: a focal length 2 % off or a lens with the rational term k4, declared exact, reaches "not
// trustworthy" in at least 95 of them. Measured (seed 1): see docs/uncertainty.md section 5.3.
class SlowModelErrors : public ::testing::TestWithParam<std::string> {};

TEST_P(SlowModelErrors, HundredTrialsReachNotTrustworthy) {
  MonteCarloOptions opt;
  opt.scenario = GetParam();
  opt.trials = 100;
  opt.noise = SolveOptions::Noise::kEstimate;
  opt.verdicts = true;
  const MonteCarloResult r = RunMonteCarlo(opt);
  EXPECT_EQ(r.failed, 0);
  const int caught = r.verdicts.count("not trustworthy") ? r.verdicts.at("not trustworthy") : 0;
  std::printf("%s: not trustworthy in %d of %d\n", GetParam().c_str(), caught, r.trials);
  EXPECT_GE(caught, 95);
}

INSTANTIATE_TEST_SUITE_P(Slow,
                         SlowModelErrors,
                         ::testing::Values("multi_camera_focal", "multi_camera_rational"));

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

// eye_in_hand_planar (the flange tilted about axes within 3 deg of one plane, issue 23), 100 trials with the
// noise learned: every kind's ANEES inside its 99 % band (chi-square on 6 x 100 dof), and the hand-eye's RMSE
// within 8 % of the bound. Measured (seed 1): hand_eye 1.130, target 1.079, band [0.858, 1.155].
TEST(SlowPlanar, HundredTrialsWithTheNoiseLearnedAreInTheir99PercentBand) {
  MonteCarloOptions opt;
  opt.scenario = "eye_in_hand_planar";
  opt.trials = 100;
  opt.noise = SolveOptions::Noise::kEstimate;
  const MonteCarloResult r = RunMonteCarlo(opt);
  EXPECT_EQ(r.failed, 0);
  ASSERT_TRUE(r.kinds.count("hand_eye"));
  ASSERT_TRUE(r.kinds.count("target"));
  for (const auto& [kind, s] : r.kinds) {
    EXPECT_EQ(s.samples, 100) << kind;
    EXPECT_GE(s.anees_per_dof, ChiSquareQuantile(0.005, s.dof) / s.dof) << kind;
    EXPECT_LE(s.anees_per_dof, ChiSquareQuantile(0.995, s.dof) / s.dof) << kind;
  }
  const KindStatistics& he = r.kinds.at("hand_eye");
  EXPECT_LE(he.rmse_translation_mm / he.crlb_translation_mm, 1.08);
  EXPECT_LE(he.rmse_rotation_deg / he.crlb_rotation_deg, 1.08);
}

// A cell that declares a noise ten times too small or too large: the estimated noise must come back to the
// simulated one, nothing may be dropped for it, and the covariance must stay consistent.
struct WrongNoise {
  std::string name;
  std::string group_suffix;  // the noise groups that were declared wrong ("pixels", "robot translation", ...)
  double truth;              // the simulated value, in the group's unit
  double declared_factor;    // declared = truth x this
};

void PrintTo(const WrongNoise& w, std::ostream* os) { *os << w.name; }

void ExpectNoiseLearned(const std::string& scenario, int trials, const WrongNoise& w) {
  MonteCarloOptions opt;
  opt.scenario = scenario;
  opt.trials = trials;
  opt.noise = SolveOptions::Noise::kEstimate;
  opt.overrides.pixel_noise_px = 0.5;
  // A robot noise the pixels can see (1 mm, 0.1 deg): at 0.1 mm the eye-in-hand cell's robot translation
  // has too little redundancy to be estimated at all, and is kept as declared.
  opt.overrides.robot_noise_mm = 1.0;
  opt.overrides.robot_noise_deg = 0.1;
  const double declared = w.truth * w.declared_factor;
  if (w.group_suffix == "pixels") opt.declared_pixel_noise_px = declared;
  if (w.group_suffix == "robot translation") opt.declared_robot_noise_mm = declared;
  if (w.group_suffix == "robot rotation") opt.declared_robot_noise_deg = declared;
  const MonteCarloResult r = RunMonteCarlo(opt);
  EXPECT_EQ(r.failed, 0) << w.name;
  EXPECT_EQ(r.dropped, 0) << w.name << ": observations dropped because the declared noise was wrong";
  int groups = 0;
  for (const auto& [group, n] : r.noise) {
    if (group.size() < w.group_suffix.size() ||
        group.compare(group.size() - w.group_suffix.size(), w.group_suffix.size(), w.group_suffix) != 0)
      continue;
    ++groups;
    EXPECT_NEAR(n.declared, declared, 1e-9 * declared) << w.name << " " << group;
    // A trial or two may lack the redundancy (then the group keeps its declared value there).
    EXPECT_GE(n.estimable, 0.9 * n.trials) << w.name << " " << group;
    EXPECT_NEAR(n.mean_estimated / w.truth, 1.0, 0.15) << w.name << " " << group;
  }
  EXPECT_GT(groups, 0) << w.name << ": no noise group ends in \"" << w.group_suffix << "\"";
  for (const auto& [kind, s] : r.kinds) {
    EXPECT_GT(s.anees_per_dof, 0.67) << w.name << " " << kind;
    EXPECT_LT(s.anees_per_dof, 1.5) << w.name << " " << kind;
  }
}

const std::vector<WrongNoise>& WrongNoises() {
  static const std::vector<WrongNoise> cases = {
      {"pixels_declared_10x_too_small", "pixels", 0.5, 0.1},
      {"pixels_declared_10x_too_large", "pixels", 0.5, 10},
      {"robot_translation_declared_10x_too_small", "robot translation", 1.0, 0.1},
      {"robot_rotation_declared_10x_too_large", "robot rotation", 0.1, 10},
  };
  return cases;
}

class WrongDeclaredNoise : public ::testing::TestWithParam<WrongNoise> {};

TEST_P(WrongDeclaredNoise, IsLearnedBackOnTheEyeInHandCell) {
  ExpectNoiseLearned("eye_in_hand", 30, GetParam());
}

INSTANTIATE_TEST_SUITE_P(Short, WrongDeclaredNoise, ::testing::ValuesIn(WrongNoises()), [](const auto& info) {
  return info.param.name;
});

class WrongDeclaredNoiseStudy : public ::testing::TestWithParam<WrongNoise> {};

TEST_P(WrongDeclaredNoiseStudy, IsLearnedBackOnThePapersCell) {
  ExpectNoiseLearned("paper_cell", 50, GetParam());
}

const std::vector<WrongNoise>& AllWrongNoises() {
  static const std::vector<WrongNoise> cases = [] {
    std::vector<WrongNoise> c = WrongNoises();
    c.push_back({"robot_translation_declared_10x_too_large", "robot translation", 1.0, 10});
    c.push_back({"robot_rotation_declared_10x_too_small", "robot rotation", 0.1, 0.1});
    return c;
  }();
  return cases;
}

INSTANTIATE_TEST_SUITE_P(Slow,
                         WrongDeclaredNoiseStudy,
                         ::testing::ValuesIn(AllWrongNoises()),
                         [](const auto& info) { return info.param.name; });

// The image path: every replica's images rendered (lens distortion, blur, sensor noise) and detected, the
// noise estimated. The covariance must be as consistent as on simulated observations.
class FromImages : public ::testing::TestWithParam<std::string> {};

TEST_P(FromImages, FiftyRenderedReplicasMatchTheCovariance) {
  MonteCarloOptions opt;
  opt.scenario = GetParam();
  opt.trials = 50;
  opt.noise = SolveOptions::Noise::kEstimate;
  opt.observe = [](const Simulation& sim, uint64_t seed) {
    RenderOptions ro;
    ro.seed = seed;
    return DetectRendered(sim, ro);
  };
  const MonteCarloResult r = RunMonteCarlo(opt);
  EXPECT_EQ(r.failed, 0);
  ASSERT_FALSE(r.kinds.empty());
  for (const auto& [kind, s] : r.kinds) {
    EXPECT_GT(s.anees_per_dof, 0.67) << kind;
    EXPECT_LT(s.anees_per_dof, 1.5) << kind;
  }
}

INSTANTIATE_TEST_SUITE_P(Slow, FromImages, ::testing::Values("eye_in_hand", "paper_cell"));

}  // namespace
}  // namespace cellcal

namespace cellcal {
namespace {

// The four-camera rig (multi_camera: each camera sees the board in 9 to 14 of 40 image cells, none near
// the image corners) with every camera's declared intrinsics off the truth by 2 px (1-sigma, declared as
// its intrinsics_sigma).
MonteCarloOptions PerturbedIntrinsicsRig(int trials) {
  MonteCarloOptions opt;
  opt.scenario = "multi_camera";
  opt.trials = trials;
  opt.noise = SolveOptions::Noise::kDeclared;
  opt.overrides.intrinsics_sigma_px = 2.0;
  return opt;
}

void ExpectInBand(const MonteCarloResult& r, const std::string& what) {
  EXPECT_EQ(r.failed, 0) << what;
  ASSERT_FALSE(r.kinds.empty()) << what;
  for (const auto& [kind, s] : r.kinds) {
    EXPECT_GE(s.anees_per_dof, s.anees_low) << what << " " << kind;
    EXPECT_LE(s.anees_per_dof, s.anees_high) << what << " " << kind;
  }
}

TEST(FixedIntrinsics, TheirUncertaintyIsCarriedIntoTheExtrinsics) {
  MonteCarloOptions opt = PerturbedIntrinsicsRig(30);
  const MonteCarloResult carried = RunMonteCarlo(opt);
  ExpectInBand(carried, "intrinsics fixed, their covariance carried");
  // Treated as exact, the same intrinsics make the extrinsic covariance hundreds of times too small.
  opt.consider_intrinsics = false;
  const MonteCarloResult exact = RunMonteCarlo(opt);
  ASSERT_TRUE(exact.kinds.count("camera"));
  EXPECT_GT(exact.kinds.at("camera").anees_per_dof, 10.0);
}

TEST(SlowIntrinsics, FiftyTrialsRefinedJointlyFromNominalValues) {
  MonteCarloOptions opt = PerturbedIntrinsicsRig(50);
  opt.refine_intrinsics = true;
  const MonteCarloResult r = RunMonteCarlo(opt);
  ASSERT_TRUE(r.kinds.count("intrinsics"));
  ExpectInBand(r, "intrinsics refined jointly");
}

TEST(SlowIntrinsics, FiftyTrialsFixedAtPerturbedValues) {
  ExpectInBand(RunMonteCarlo(PerturbedIntrinsicsRig(50)), "intrinsics fixed, their covariance carried");
}

}  // namespace
}  // namespace cellcal
