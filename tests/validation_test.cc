// Held-out validation and the verdict: on simulated cells the calibration factor is 1 within its spread;
// a robot declared ten times too precise and taken as declared gives sigmas that held-out snapshots
// contradict (factor above 1.5, the verdict says so, --inflate_covariance scales the covariance by it); the
// verdict names a noise estimated far from its declaration and the drop gate; the CLI writes both into the
// result.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "io/dataset_io.h"
#include "io/frame_file.h"
#include "problems/errors.h"
#include "problems/simulation/simulator.h"
#include "solver/cross_validation.h"
#include "solver/verdict.h"
#include "test_util.h"

namespace cellcal {
namespace {

SolveOptions Threads2() {
  SolveOptions o;
  o.threads = 2;
  return o;
}

bool HasReason(const Verdict& v, Rating severity, const std::string& words) {
  for (const VerdictReason& r : v.reasons)
    if (r.severity == severity && r.finding.find(words) != std::string::npos) return true;
  return false;
}

std::string Reasons(const Verdict& v) {
  std::string s = std::string(RatingName(v.rating)) + "\n";
  for (const VerdictReason& r : v.reasons) s += "  " + r.finding + "\n";
  return s;
}

TEST(CrossValidation, HonestOnSimulatedCells) {
  for (const std::string scenario : {"paper_cell", "eye_in_hand", "eye_to_hand"}) {
    const SolveResult r = SolveBundleAdjustment(Simulate(scenario, 3, {}).dataset, Threads2());
    CrossValidationOptions co;
    co.threads = 2;
    const CrossValidationResult cv = CrossValidate(r, co);
    EXPECT_EQ(cv.folds, r.problem->num_snapshots()) << scenario;
    EXPECT_EQ(cv.failed_folds, 0) << scenario;
    EXPECT_GT(cv.points, 200) << scenario;
    EXPECT_EQ(cv.unpredictable, 0) << scenario;
    // Several hundred points, strongly correlated within a snapshot: a spread of about 10 %.
    EXPECT_GT(cv.calibration_factor, 0.8) << scenario;
    EXPECT_LT(cv.calibration_factor, 1.25) << scenario;
    ASSERT_EQ(static_cast<int>(cv.snapshots.size()), r.problem->num_snapshots());
    for (const HeldOutSnapshot& h : cv.snapshots) EXPECT_GT(h.points, 0) << scenario << " " << h.snapshot_id;
    // Honest, and so the verdict is good.
    const Verdict v = AssessSolution(r, nullptr, &cv);
    EXPECT_EQ(v.rating, Rating::kGood) << scenario << "\n" << Reasons(v);
    EXPECT_FALSE(v.suspect);
  }
}

TEST(CrossValidation, FoldsAreChecked) {
  const SolveResult r = SolveBundleAdjustment(Simulate("eye_in_hand", 1, {}).dataset, Threads2());
  CrossValidationOptions co;
  co.folds = 1;
  EXPECT_THROW(CrossValidate(r, co), InputError);
  co.folds = 4;
  const CrossValidationResult cv = CrossValidate(r, co);
  EXPECT_EQ(cv.folds, 4);
  for (const HeldOutSnapshot& h : cv.snapshots) EXPECT_LT(h.fold, 4);
}

// A robot ten times less precise than declared, the noise taken as declared: the hand-eye's sigmas are too
// small, and the snapshots the solve did not see say so. Estimated, the noise is right and they agree.
TEST(CrossValidation, CatchesOverconfidentSigmas) {
  SimulationOverrides ov;
  ov.robot_noise_mm = 1.0, ov.robot_noise_deg = 0.1;
  Dataset d = Simulate("eye_in_hand", 2, ov).dataset;
  d.cell.robot.noise_translation_m = 1e-4, d.cell.robot.noise_rotation_rad = DegToRad(0.01);
  SolveOptions declared = Threads2();
  declared.noise = SolveOptions::Noise::kDeclared;
  declared.outlier_sigma = 0;  // as declared, the rejection would drop good points: keep them all
  CrossValidationOptions co;
  co.threads = 2;
  const SolveResult wrong = SolveBundleAdjustment(d, declared);
  const CrossValidationResult cv_wrong = CrossValidate(wrong, co);
  EXPECT_GT(cv_wrong.calibration_factor, 1.5);
  const Verdict v = AssessSolution(wrong, nullptr, &cv_wrong);
  EXPECT_NE(v.rating, Rating::kGood) << Reasons(v);
  EXPECT_TRUE(HasReason(v, Rating::kUseWithCaution, "calibration factor") ||
              HasReason(v, Rating::kNotTrustworthy, "calibration factor"))
      << Reasons(v);
  const SolveResult estimated = SolveBundleAdjustment(d, Threads2());
  const CrossValidationResult cv_right = CrossValidate(estimated, co);
  EXPECT_GT(cv_right.calibration_factor, 0.8);
  EXPECT_LT(cv_right.calibration_factor, 1.25);
  // The verdict names the robot's noise, estimated far from its declaration.
  const Verdict named = AssessSolution(estimated, nullptr, &cv_right);
  EXPECT_TRUE(HasReason(named, Rating::kUseWithCaution, "robot translation")) << Reasons(named);
  EXPECT_TRUE(HasReason(named, Rating::kUseWithCaution, "robot rotation")) << Reasons(named);
}

// More than 10 % of the points dropped: suspect, and said.
TEST(Verdict, DropGateMakesTheResultSuspect) {
  SimulationOverrides ov;
  ov.outliers = 0.15;
  const SolveResult r = SolveBundleAdjustment(Simulate("paper_cell", 2, ov).dataset, Threads2());
  ASSERT_GT(r.dropped_fraction, 0.10);
  const Verdict v = AssessSolution(r, nullptr, nullptr);
  EXPECT_TRUE(v.suspect);
  EXPECT_EQ(v.rating, Rating::kUseWithCaution) << Reasons(v);
  EXPECT_TRUE(HasReason(v, Rating::kUseWithCaution, "dropped as outliers")) << Reasons(v);
}

// The CLI: --cross_validate alone and =K, the verdict in the summary and the result, --inflate_covariance
// scaling the sigmas by the factor, and a bad K refused.
TEST(Verdict, SolveWritesCrossValidationAndVerdict) {
  test::TempDir tmp;
  const std::string ds = tmp / "ds";
  ASSERT_EQ(
      test::RunCellcal("simulate --scenario=eye_in_hand --seed=2 --robot_noise_mm=1 --robot_noise_deg=0.1 "
                       "--out=" +
                       ds)
          .exit_code,
      0);
  ASSERT_TRUE(test::EditFile(ds + "/cell.yaml", "noise: {translation_mm: 1, rotation_deg: 0.1}",
                             "noise: {translation_mm: 0.1, rotation_deg: 0.01}"));
  const std::string common = "solve --quiet --noise=declared --outlier_sigma=0 --dataset=" + ds;
  const auto plain = test::RunCellcal(common + " --cross_validate --out=" + (tmp / "a.yaml"));
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_NE(plain.out.find("cross-validation (20 folds"), std::string::npos) << plain.out;
  EXPECT_NE(plain.out.find("verdict: "), std::string::npos) << plain.out;
  const std::string a = test::ReadFile(tmp / "a.yaml");
  EXPECT_NE(a.find("cross_validation:\n  folds: 20"), std::string::npos);
  EXPECT_NE(a.find("verdict:\n  rating: "), std::string::npos);
  const auto inflated = test::RunCellcal(common + " --inflate_covariance --out=" + (tmp / "b.yaml"));
  ASSERT_EQ(inflated.exit_code, 0) << inflated.err;
  const Truth ra = ReadTruth(tmp / "a.yaml"), rb = ReadTruth(tmp / "b.yaml");
  const Frame *ha = ra.frames.Find("camera/arm"), *hb = rb.frames.Find("camera/arm");
  ASSERT_TRUE(ha && hb && ha->covariance && hb->covariance);
  const double ratio = std::sqrt((*hb->covariance)(3, 3) / (*ha->covariance)(3, 3));
  const std::string factor_key = "calibration_factor: ";
  const size_t at = a.find(factor_key, a.find("cross_validation:"));
  ASSERT_NE(at, std::string::npos);
  const double factor = std::stod(a.substr(at + factor_key.size()));
  EXPECT_GT(factor, 1.5);
  EXPECT_NEAR(ratio, factor, 1e-6 * factor);
  EXPECT_EQ(test::RunCellcal(common + " --cross_validate=1 --out=" + (tmp / "c.yaml")).exit_code, 2);
  const auto five = test::RunCellcal(common + " --cross_validate=5 --out=" + (tmp / "d.yaml"));
  ASSERT_EQ(five.exit_code, 0) << five.err;
  EXPECT_NE(test::ReadFile(tmp / "d.yaml").find("cross_validation:\n  folds: 5"), std::string::npos);
}

}  // namespace
}  // namespace cellcal

namespace cellcal {
namespace {

// A camera of the four-camera rig that saw the moving board at another moment than the others (every one of
// its views shifted as a whole by 1.5 px, as a time offset does) is named; the rig as simulated is not.
TEST(Verdict, NamesACameraWhoseViewsOfTheMovingBoardAreShifted) {
  Simulation sim = Simulate("multi_camera", 2, {});
  const SolveResult clean = SolveBundleAdjustment(sim.dataset, Threads2());
  const Verdict v_clean = AssessSolution(clean, nullptr, nullptr);
  for (const VerdictReason& r : v_clean.reasons)
    EXPECT_EQ(r.finding.find("shifted as a whole"), std::string::npos) << r.finding;
  const int shifted = sim.dataset.cell.CameraIndex("cam_2");
  ASSERT_GE(shifted, 0);
  std::map<int, Eigen::Vector2d> offset;  // per snapshot
  for (Observation& o : sim.dataset.observations) {
    if (o.camera != shifted) continue;
    if (!offset.count(o.snapshot)) {
      const double a = 2.399963 * o.snapshot;  // directions spread round the circle
      offset[o.snapshot] = 1.5 * Eigen::Vector2d(std::cos(a), std::sin(a));
    }
    o.u_px += offset[o.snapshot].x(), o.v_px += offset[o.snapshot].y();
  }
  const SolveResult r = SolveBundleAdjustment(sim.dataset, Threads2());
  const Verdict v = AssessSolution(r, nullptr, nullptr);
  EXPECT_TRUE(
      HasReason(v, Rating::kUseWithCaution, "camera cam_2: its views of the moving board are shifted"))
      << Reasons(v);
  for (const VerdictReason& reason : v.reasons) {
    if (reason.finding.find("shifted as a whole") == std::string::npos) continue;
    EXPECT_NE(reason.finding.find("cam_2"), std::string::npos) << reason.finding;
  }
}

}  // namespace
}  // namespace cellcal
