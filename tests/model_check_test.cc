// The held intrinsics checked against refining them (solver/model_check.h). A four-camera rig filming a
// moving board with one camera's focal length declared 2 % off and exact: the camera's pose absorbs it, the
// residuals look like noise, the residual-structure test sees nothing, and the answer is tens of sigma off.
// The model check must reject that camera and only it, say "not trustworthy", and its shift must point back
// towards the truth; with the right intrinsics, or wrong ones declared with a sigma that covers the error,
// it must not reject. A lens with the rational terms k4-k6: held at its 5 coefficients, rejected; refined,
// absorbed. The slow study counts the focal case both ways over 100 seeds each.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "problems/simulation/simulator.h"
#include "solver/parameter_table.h"
#include "solver/solve_cell.h"
#include "test_util.h"

namespace cellcal {
namespace {

constexpr int kCamera = 2;
constexpr double kFocalError = 1.02;

// The multi-camera rig, camera kCamera's declared focal length `factor` times the true one (the pixels are
// made with the truth), with a declared 1-sigma of `sigma_px` on fx, fy, cx, cy (none: exact).
Simulation Rig(uint64_t seed, double factor, std::optional<double> sigma_px = std::nullopt) {
  Simulation sim = Simulate("multi_camera", seed, SimulationOverrides());
  Camera& c = sim.dataset.cell.cameras[kCamera];
  c.intrinsics.fx_px *= factor;
  c.intrinsics.fy_px *= factor;
  if (sigma_px) {
    c.intrinsics_sigma = Camera::IntrinsicsSigma();
    c.intrinsics_sigma->focal_px = *sigma_px;
    c.intrinsics_sigma->center_px = *sigma_px;
    c.intrinsics_sigma->distortion.assign(c.intrinsics.distortion.size(), 1e-3);
  }
  return sim;
}

// The rig whose camera kCamera's true lens has the rational terms k4-k6 as well: every pixel of its views
// moved from the declared (5-coefficient) lens's projection to the 8-coefficient one's.
Simulation RationalLens(uint64_t seed, double k4, double k5, double k6) {
  Simulation sim = Simulate("multi_camera", seed, SimulationOverrides());
  const auto cp = CellProblem::Make(sim.dataset);
  const std::vector<Pose> truth = cp->PosesFrom(sim.truth.frames);
  const CameraIntrinsics& declared = sim.intrinsics[kCamera];
  CameraIntrinsics lens = declared;
  lens.distortion.resize(8, 0.0);
  lens.distortion[5] = k4, lens.distortion[6] = k5, lens.distortion[7] = k6;
  for (const TargetView& view : cp->views()) {
    if (cp->images()[view.image].camera != kCamera) continue;
    const Pose camera_from_target =
        WorldFrom(view.camera_chain, truth).Inverse() * WorldFrom(view.target_chain, truth);
    for (int i = view.first; i < view.end; ++i) {
      Eigen::Vector2d five, eight;
      const Eigen::Vector3d p = camera_from_target * cp->PointInTarget(i);
      if (!Project(declared, p, &five) || !Project(lens, p, &eight)) continue;
      sim.dataset.observations[i].u_px += eight.x() - five.x();
      sim.dataset.observations[i].v_px += eight.y() - five.y();
    }
  }
  sim.intrinsics[kCamera] = lens;
  return sim;
}

CellSolution Solve(const Simulation& sim) {
  CellSolveOptions o;
  o.solve.threads = 1;
  return SolveCell(CellProblem::Make(sim.dataset), o);
}

const IntrinsicsCandidate* Candidate(const ModelCheck& m, const std::string& camera) {
  for (const IntrinsicsCandidate& c : m.intrinsics)
    if (c.camera == camera) return &c;
  return nullptr;
}

int Rejected(const ModelCheck& m) {
  int n = 0;
  for (const IntrinsicsCandidate& c : m.intrinsics) n += c.rejected;
  return n;
}

TEST(ModelCheck, WrongFocalLengthDeclaredExactIsNotTrustworthy) {
  const Simulation sim = Rig(3, kFocalError);
  const CellSolution s = Solve(sim);
  ASSERT_TRUE(s.model_check.run) << s.model_check.note;
  const std::string name = sim.dataset.cell.cameras[kCamera].name;
  const IntrinsicsCandidate* c = Candidate(s.model_check, name);
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE(c->rejected) << c->statistic << " vs " << c->threshold;
  EXPECT_EQ(Rejected(s.model_check), 1) << "one camera's focal length, one rejection";
  EXPECT_EQ(s.verdict.rating, Rating::kNotTrustworthy);
  bool named = false;
  for (const VerdictReason& r : s.verdict.reasons)
    named = named || (r.severity == Rating::kNotTrustworthy &&
                      r.finding.find("camera " + name + "'s held intrinsics") == 0);
  EXPECT_TRUE(named);
  // The shift points back towards the truth: the camera's translation error at least halved.
  const std::string frame = "camera/" + name;
  const Frame* truth = sim.truth.frames.Find(frame);
  const Frame* estimate = s.result.frames.Find(frame);
  ASSERT_TRUE(truth && estimate);
  ASSERT_FALSE(c->frames.empty());
  ASSERT_EQ(c->frames.front().frame, frame);
  const Eigen::Vector3d error =
      estimate->parent_from_frame.translation - truth->parent_from_frame.translation;
  const Eigen::Vector3d corrected = error + c->frames.front().translation_mm * 1e-3;
  EXPECT_GT(error.norm(), 0.01) << "the wrong focal length moves the camera by centimetres";
  EXPECT_LT(corrected.norm(), 0.5 * error.norm());
  // The model term carries it, far beyond the noise term.
  const FrameShift term = s.model_check.ModelTerm(frame);
  EXPECT_GT(term.translation_mm.maxCoeff(), 10.0);
  EXPECT_GT(term.sigmas, kModelShiftSigmas);
}

TEST(ModelCheck, RightIntrinsicsAreNotRejected) {
  for (uint64_t seed : {1, 2}) {
    const CellSolution s = Solve(Rig(seed, 1.0));
    ASSERT_TRUE(s.model_check.run) << s.model_check.note;
    EXPECT_EQ(s.model_check.intrinsics.size(), 4u);
    EXPECT_EQ(Rejected(s.model_check), 0) << "seed " << seed;
    EXPECT_EQ(s.model_check.ModelTerm("camera/cam_1").sigmas, 0.0);
  }
}

// Declared 2 % off with a sigma that covers it (18 px off, 15 px declared): the declared uncertainty is
// already in the covariance, and the test weighs the gradient against it.
TEST(ModelCheck, ErrorWithinTheDeclaredSigmaIsNotRejected) {
  const CellSolution s = Solve(Rig(3, kFocalError, 15.0));
  ASSERT_TRUE(s.model_check.run) << s.model_check.note;
  EXPECT_EQ(Rejected(s.model_check), 0);
  // The same error declared with 1 px is rejected.
  const CellSolution tight = Solve(Rig(3, kFocalError, 1.0));
  const IntrinsicsCandidate* c = Candidate(tight.model_check, "cam_2");
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE(c->rejected);
}

// A lens with the rational terms (k4 0.2: 1.5 px RMS misfit) held at its 5-coefficient part: rejected, and
// the verdict names the camera. Solved with --refine_intrinsics, its 5 coefficients absorb the rational
// terms here (the residuals at the noise), the test of k4-k6 must not reject, and the camera's error must be
// within its reported sigma.
TEST(ModelCheck, RationalLens) {
  const Simulation sim = RationalLens(3, 0.2, 0.0, 0.0);
  const CellSolution held = Solve(sim);
  const IntrinsicsCandidate* c = Candidate(held.model_check, "cam_2");
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE(c->rejected);
  EXPECT_EQ(held.verdict.rating, Rating::kNotTrustworthy);
  CellSolveOptions o;
  o.solve.threads = 1;
  o.solve.refine_intrinsics = true;
  const CellSolution refined = SolveCell(CellProblem::Make(sim.dataset), o);
  ASSERT_TRUE(refined.model_check.run) << refined.model_check.note;
  EXPECT_TRUE(refined.model_check.intrinsics_refined);
  EXPECT_EQ(Rejected(refined.model_check), 0);
  for (const IntrinsicsCandidate& k : refined.model_check.intrinsics) EXPECT_TRUE(k.rational) << k.model;
  EXPECT_LT(refined.result.per_camera.at("cam_2").rms_px, 0.55);
  const Frame* truth = sim.truth.frames.Find("camera/cam_2");
  const Frame* estimate = refined.result.frames.Find("camera/cam_2");
  ASSERT_TRUE(truth && estimate && estimate->covariance);
  const Eigen::Vector3d e = estimate->parent_from_frame.translation - truth->parent_from_frame.translation;
  const Eigen::Matrix3d C = estimate->covariance->bottomRightCorner<3, 3>();
  EXPECT_LT(e.dot(C.ldlt().solve(e)), 16.27) << "chi-square(3) at 99.9 %";
}

TEST(ModelCheck, NotRunBeyondMaxSnapshotsSayingSo) {
  const Simulation sim = Rig(1, 1.0);
  CellSolveOptions o;
  o.solve.threads = 1;
  o.model_check->max_snapshots = 10;
  const CellSolution large = SolveCell(CellProblem::Make(sim.dataset), o);
  EXPECT_FALSE(large.model_check.run);
  EXPECT_NE(large.model_check.note.find("snapshots"), std::string::npos) << large.model_check.note;
  bool said = false;
  for (const VerdictReason& r : large.verdict.reasons)
    said = said || r.finding.find("the held intrinsics were not checked: ") == 0;
  EXPECT_TRUE(said) << "the verdict notes that the check did not run";
  o.model_check->always = true;
  EXPECT_TRUE(SolveCell(CellProblem::Make(sim.dataset), o).model_check.run);
}

// Where the cameras' clock offsets are modelled, the board's motion enters the residuals as a twist fixed per
// build and the score test does not hold (the reference camera's exact intrinsics were rejected in 5 of 6
// seeds of multi_camera_unsync): not run, saying so.
TEST(ModelCheck, NotRunWhereClockOffsetsAreModelled) {
  CellSolveOptions o;
  o.solve.threads = 1;
  const CellSolution s =
      SolveCell(CellProblem::Make(Simulate("multi_camera_unsync", 1, SimulationOverrides()).dataset), o);
  EXPECT_FALSE(s.model_check.run);
  EXPECT_NE(s.model_check.note.find("clock offsets"), std::string::npos) << s.model_check.note;
  EXPECT_NE(s.verdict.rating, Rating::kNotTrustworthy);
}

// The cure the verdict names: refining the rejected camera alone. Its pose comes back within its sigma, the
// other cameras keep their declared intrinsics, and nothing is rejected any more.
TEST(ModelCheck, RefiningTheRejectedCameraAlone) {
  const Simulation sim = Rig(3, kFocalError);
  CellSolveOptions o;
  o.solve.threads = 1;
  o.solve.refine_intrinsics = true;
  o.solve.refined_cameras = {kCamera};
  const CellSolution s = SolveCell(CellProblem::Make(sim.dataset), o);
  for (int c = 0; c < 4; ++c) {
    if (c == kCamera) continue;
    EXPECT_EQ(s.result.intrinsics[c].fx_px, sim.dataset.cell.cameras[c].intrinsics.fx_px) << "camera " << c;
    EXPECT_EQ(s.covariance->Find(kIntrinsicsKind, c), nullptr) << "camera " << c << " is not an unknown";
  }
  EXPECT_NE(s.covariance->Find(kIntrinsicsKind, kCamera), nullptr);
  EXPECT_NEAR(s.result.intrinsics[kCamera].fx_px, 900.0, 3 * 3.5) << "the true focal length";
  EXPECT_EQ(Rejected(s.model_check), 0);
  EXPECT_NE(s.verdict.rating, Rating::kNotTrustworthy);
  const std::string frame = "camera/" + sim.dataset.cell.cameras[kCamera].name;
  const Frame* truth = sim.truth.frames.Find(frame);
  const Frame* estimate = s.result.frames.Find(frame);
  ASSERT_TRUE(truth && estimate && estimate->covariance);
  const Eigen::Vector3d e = estimate->parent_from_frame.translation - truth->parent_from_frame.translation;
  const Eigen::Matrix3d C = estimate->covariance->bottomRightCorner<3, 3>();
  EXPECT_LT(e.dot(C.ldlt().solve(e)), 16.27) << "chi-square(3) at 99.9 %";
}

TEST(ModelCheck, FlagIsChecked) {
  const test::RunResult r = test::RunCellcal("solve --dataset=x --out=/tmp/x.yaml --model_check=maybe");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--model_check=maybe"), std::string::npos) << r.err;
  test::TempDir tmp;
  const std::string d = tmp / "rig";
  ASSERT_EQ(test::RunCellcal("simulate --scenario=multi_camera --seed=1 --out=" + d).exit_code, 0);
  const test::RunResult cam = test::RunCellcal("solve --dataset=" + d + " --out=" + (tmp / "r.yaml") +
                                               " --refine_intrinsics_of=cam_9");
  EXPECT_EQ(cam.exit_code, 2);
  EXPECT_NE(cam.err.find("no camera 'cam_9' in cell.yaml (its cameras: cam_0, cam_1, cam_2, cam_3)"),
            std::string::npos)
      << cam.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "r.yaml"));
}

// 100 seeds each way: the 2 % focal error declared exact reaches "not trustworthy" in at least 95 of them,
// the right intrinsics are rejected in at most 2 (the level is 0.1 % per camera and test).
TEST(SlowModelCheck, DetectionAndFalseAlarms) {
  int caught = 0, false_alarms = 0;
  const int trials = 100;
  for (int seed = 1; seed <= trials; ++seed) {
    caught += Solve(Rig(seed, kFocalError)).verdict.rating == Rating::kNotTrustworthy;
    false_alarms += Rejected(Solve(Rig(seed, 1.0)).model_check) > 0;
  }
  RecordProperty("caught", caught);
  RecordProperty("false_alarms", false_alarms);
  std::printf("caught %d / %d, false alarms %d / %d\n", caught, trials, false_alarms, trials);
  EXPECT_GE(caught, 95);
  EXPECT_LE(false_alarms, 2);
}

}  // namespace
}  // namespace cellcal
