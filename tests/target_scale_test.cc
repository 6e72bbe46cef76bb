// The targets' declared size against the robot's translations (solver/target_scale.h). An eye-in-hand cell
// whose chessboard is declared 3 % larger than printed: the camera's depth absorbs it, the hand-eye moves by
// centimetres, and only the robot's translations say so. The check must find the print scale the truth has,
// within its sigma, and call the answer not trustworthy; solved at the estimated scale the hand-eye is back
// within a millimetre, its sigma carrying the scale's. At the right size it fits; without a robot it is not
// run.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <nlohmann/json.hpp>

#include "problems/simulation/simulator.h"
#include "solver/covariance.h"
#include "solver/solve_cell.h"
#include "test_util.h"

namespace cellcal {
namespace {

constexpr double kDeclaredOverTrue = 1.03;

Simulation Declared(const std::string& scenario, uint64_t seed, double declared_over_true) {
  Simulation sim = Simulate(scenario, seed, SimulationOverrides());
  sim.dataset = WithTargetsScaled(sim.dataset, declared_over_true);
  return sim;
}

CellSolution Solve(const Simulation& sim, bool estimate = false) {
  CellSolveOptions o;
  o.solve.threads = 1;
  o.estimate_target_scale = estimate;
  return SolveCell(CellProblem::Make(sim.dataset), o);
}

Vector6d HandEyeError(const Simulation& sim, const CellSolution& s) {
  const Frame* truth = sim.truth.frames.Find("camera/arm");
  const Frame* estimate = s.result.frames.Find("camera/arm");
  EXPECT_TRUE(truth && estimate);
  return TangentError(truth->parent_from_frame, estimate->parent_from_frame);
}

TEST(TargetScale, APrintSmallerThanDeclaredIsFoundAndNotTrusted) {
  const Simulation sim = Declared("eye_in_hand", 1, kDeclaredOverTrue);
  const CellSolution s = Solve(sim);
  const TargetScale& t = s.target_scale;
  ASSERT_TRUE(t.run && t.determined) << t.note;
  EXPECT_TRUE(t.rejected) << t.z;
  EXPECT_NEAR(t.scale, 1.0 / kDeclaredOverTrue, 3.0 * t.sigma);
  EXPECT_LT(t.sigma, 0.01);
  EXPECT_GT(HandEyeError(sim, s).tail<3>().norm(), 0.005) << "the wrong size moves the hand-eye by mm";
  ASSERT_FALSE(t.frames.empty());
  EXPECT_EQ(t.frames.front().frame, "camera/arm");
  EXPECT_EQ(s.verdict.rating, Rating::kNotTrustworthy);
  bool named = false;
  for (const VerdictReason& r : s.verdict.reasons)
    named = named || r.finding.find("the targets' declared sizes and the robot's translations disagree") == 0;
  EXPECT_TRUE(named);
}

TEST(TargetScale, SolvedAtTheEstimatedScaleTheHandEyeIsBack) {
  const Simulation sim = Declared("eye_in_hand", 1, kDeclaredOverTrue);
  const CellSolution s = Solve(sim, true);
  const TargetScale& t = s.target_scale;
  ASSERT_TRUE(t.estimated) << t.note;
  EXPECT_NEAR(t.scale, 1.0 / kDeclaredOverTrue, 3.0 * t.sigma);
  const Vector6d e = HandEyeError(sim, s);
  EXPECT_LT(e.tail<3>().norm(), 1e-3);
  EXPECT_NE(s.verdict.rating, Rating::kNotTrustworthy);
  // The hand-eye's covariance carries the scale's sigma: its error is within 3 sigma per axis.
  const Frame* he = s.result.frames.Find("camera/arm");
  ASSERT_TRUE(he && he->covariance);
  for (int i = 3; i < 6; ++i) EXPECT_LT(std::abs(e[i]), 3.0 * std::sqrt((*he->covariance)(i, i))) << i;
}

TEST(TargetScale, TheRightSizeFitsAndNoRobotIsNotChecked) {
  const CellSolution right = Solve(Simulate("eye_in_hand", 1, SimulationOverrides()));
  ASSERT_TRUE(right.target_scale.determined) << right.target_scale.note;
  EXPECT_FALSE(right.target_scale.rejected) << right.target_scale.z;
  EXPECT_NEAR(right.target_scale.scale, 1.0, 3.3 * right.target_scale.sigma);
  const CellSolution rig = Solve(Simulate("multi_camera", 1, SimulationOverrides()));
  EXPECT_FALSE(rig.target_scale.run);
  EXPECT_NE(rig.target_scale.note.find("without a robot"), std::string::npos) << rig.target_scale.note;
}

// Where the declared size fits, the profile linearised at the solution is the answer (no re-solve); it
// agrees with the re-solved profile (a parabola through re-solves 1 % apart): the scale within 0.1 of its
// sigma, the sigma within 2 %, each static frame's change per unit of scale within 2 % of the largest (the
// right size, and a print 0.05 % off).
TEST(TargetScale, TheLinearisedProfileAgreesWithTheResolvedOne) {
  for (double declared_over_true : {1.0, 1.0005}) {
    const Simulation sim = Declared("eye_in_hand", 2, declared_over_true);
    const CellSolution s = Solve(sim);
    const TargetScale& lin = s.target_scale;
    ASSERT_TRUE(lin.determined) << lin.note;
    ASSERT_TRUE(lin.linearised) << "z " << lin.z;
    EXPECT_EQ(lin.solves, 0);
    TargetScaleOptions resolved;
    resolved.linear_max_z = 0;
    const TargetScale full = CheckTargetScale(s.result, *s.covariance, resolved);
    ASSERT_TRUE(full.determined && !full.linearised) << full.note;
    EXPECT_GT(full.solves, 2);
    EXPECT_NEAR(lin.scale, full.scale, 0.1 * full.sigma) << declared_over_true;
    EXPECT_NEAR(lin.sigma, full.sigma, 0.02 * full.sigma) << declared_over_true;
    double largest = 0;
    for (const Vector6d& d : full.per_unit_scale) largest = std::max(largest, d.norm());
    ASSERT_GT(largest, 0);
    for (int i = 0; i < s.result.problem->num_frames(); ++i) {
      if (s.result.problem->frames()[i].per_snapshot()) continue;
      EXPECT_LT((lin.per_unit_scale[i] - full.per_unit_scale[i]).norm(), 0.02 * largest)
          << s.result.problem->frames()[i].name;
    }
  }
}

// Through the binary: the flags, the summary's line, the result file's section and --json.
TEST(TargetScale, CommandReportsAndEstimatesTheScale) {
  test::TempDir tmp;
  const std::string ds = tmp / "eih";
  ASSERT_EQ(test::RunCellcal("simulate --scenario=eye_in_hand --seed=1 --out=" + ds).exit_code, 0);
  ASSERT_TRUE(test::EditFile(ds + "/cell.yaml", "square_m: 0.03", "square_m: 0.0309"));
  const auto checked = test::RunCellcal("solve --dataset=" + ds + " --out=" + (tmp / "r.yaml") + " --json");
  ASSERT_EQ(checked.exit_code, 0) << checked.err;
  const nlohmann::json j = nlohmann::json::parse(checked.out);
  EXPECT_TRUE(j["target_scale"]["rejected"].get<bool>());
  EXPECT_NEAR(j["target_scale"]["scale"].get<double>(), 0.03 / 0.0309, 0.01);
  EXPECT_TRUE(YAML::LoadFile(tmp / "r.yaml")["target_scale"]["rejected"].as<bool>());
  const auto estimated =
      test::RunCellcal("solve --estimate_target_scale --dataset=" + ds + " --out=" + (tmp / "e.yaml"));
  ASSERT_EQ(estimated.exit_code, 0) << estimated.err;
  EXPECT_NE(estimated.out.find("targets' print scale, estimated from the robot's translations"),
            std::string::npos)
      << estimated.out;
  EXPECT_TRUE(YAML::LoadFile(tmp / "e.yaml")["target_scale"]["estimated"].as<bool>());
  // The report draws the residuals at the estimated size: as small as the solve's.
  const auto report = test::RunCellcal("report --dataset=" + ds + " --result=" + (tmp / "e.yaml") +
                                       " --out=" + (tmp / "e.html"));
  if (report.exit_code != 0 && report.err.find("librar") != std::string::npos) GTEST_SKIP() << report.err;
  ASSERT_EQ(report.exit_code, 0) << report.err;
  const std::string html = test::ReadFile(tmp / "e.html");
  const size_t from = html.find("id=\"data\">") + 10;
  const nlohmann::json data = nlohmann::json::parse(html.substr(from, html.find("</script>", from) - from));
  const double solved =
      YAML::LoadFile(tmp / "e.yaml")["reprojection_rms_px"]["per_camera"]["arm"]["rms_px"].as<double>();
  EXPECT_NEAR(data["rms"]["per_camera"][0]["rms_px"].get<double>(), solved, 1e-6);
  EXPECT_EQ(test::RunCellcal("solve --target_scale_check=sometimes --dataset=" + ds).exit_code, 2);
}

}  // namespace
}  // namespace cellcal
