// The noise models judged by held-out prediction (solver/held_out_choice.h). An eye-in-hand cell whose robot
// errs 1 mm / 0.1 deg but is declared ten times tighter: the learned noise is used, and held-out prediction
// must confirm it against the declared one (the truth is the simulated noise). Where the learned noise agrees
// with the declared one there is nothing to compare. Through the binary, --json lists the alternative.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "problems/simulation/simulator.h"
#include "solver/solve_cell.h"
#include "test_util.h"

namespace cellcal {
namespace {

CellSolveOptions WithCrossValidation() {
  CellSolveOptions o;
  o.solve.threads = 2;
  o.cross_validation = CrossValidationOptions();
  o.cross_validation->threads = 2;
  return o;
}

Simulation RobotDeclaredTight(uint64_t seed) {
  SimulationOverrides o;
  o.robot_noise_mm = 1.0;
  o.robot_noise_deg = 0.1;
  Simulation sim = Simulate("eye_in_hand", seed, o);
  sim.dataset.cell.robot.noise_translation_m = 1e-4;
  sim.dataset.cell.robot.noise_rotation_rad = 0.01 * M_PI / 180;
  return sim;
}

TEST(HeldOutChoice, ConfirmsTheLearnedNoiseWhereTheDeclaredIsWrong) {
  for (uint64_t seed : {1, 2}) {
    const CellSolution s =
        SolveCell(CellProblem::Make(RobotDeclaredTight(seed).dataset), WithCrossValidation());
    ASSERT_TRUE(s.noise_choice.has_value()) << "seed " << seed;
    const HeldOutCandidate& c = *s.noise_choice;
    EXPECT_EQ(c.model, "the noise as declared");
    EXPECT_TRUE(c.cross_validation.applicable());
    EXPECT_FALSE(c.predicts_better) << c.cross_validation.log_score << " vs "
                                    << s.cross_validation->log_score;
    EXPECT_LT(s.cross_validation->log_score, c.cross_validation.log_score)
        << "the learned noise predicts better";
    // Declared ten times too tight, its sigmas are too small for the snapshots it did not see.
    EXPECT_GT(c.cross_validation.calibration_factor, 2.0);
    EXPECT_LT(s.cross_validation->calibration_factor, 1.5);
    EXPECT_FALSE(c.largest_shift.frame.empty());
    bool confirmed = false;
    for (const VerdictReason& r : s.verdict.reasons)
      confirmed = confirmed || r.finding.find("confirms the learned noise") != std::string::npos;
    EXPECT_TRUE(confirmed);
  }
}

TEST(HeldOutChoice, NothingToCompareWhereTheNoiseAgrees) {
  const CellSolution s =
      SolveCell(CellProblem::Make(Simulate("eye_in_hand", 1, {}).dataset), WithCrossValidation());
  ASSERT_TRUE(s.cross_validation.has_value());
  for (const NoiseGroupEstimate& g : s.result.noise_estimates)
    ASSERT_TRUE(!g.estimable || g.agrees_with_declared) << g.name;
  EXPECT_FALSE(s.noise_choice.has_value());
}

TEST(HeldOutChoice, JsonListsTheAlternative) {
  test::TempDir tmp;
  const std::string d = tmp / "cell";
  ASSERT_EQ(
      test::RunCellcal("simulate --scenario=eye_in_hand --seed=1 --robot_noise_mm=1 --out=" + d).exit_code,
      0);
  // Declared ten times tighter than simulated.
  const std::string cell = test::ReadFile(d + "/cell.yaml");
  const size_t at = cell.find("translation_mm: 1");
  ASSERT_NE(at, std::string::npos) << cell.substr(0, 400);
  ASSERT_TRUE(test::EditFile(d + "/cell.yaml", "translation_mm: 1", "translation_mm: 0.1"));
  const test::RunResult r =
      test::RunCellcal("solve --json --cross_validate --dataset=" + d + " --out=" + (tmp / "r.yaml"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["cross_validation"]["alternatives"].size(), 1u) << r.out.substr(0, 2000);
  const nlohmann::json& a = j["cross_validation"]["alternatives"][0];
  EXPECT_EQ(a["model"], "the noise as declared");
  EXPECT_GT(a["rms_px"].get<double>(), 0.0);
  EXPECT_FALSE(a["predicts_better"].get<bool>());
}

}  // namespace
}  // namespace cellcal
