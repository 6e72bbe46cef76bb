// The joint bundle adjustment against simulated ground truth, from no initial guess: exact recovery on
// noise-free data, accuracy and convergence over 20 noisy paper cells, outliers found and dropped,
// multi-object and camera-only rigs, and ill-posed problems refused with the reason.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <set>

#include "problems/errors.h"
#include "problems/simulation/simulator.h"
#include "solver/bundle_adjustment.h"
#include "solver/compare.h"
#include "solver/covariance.h"
#include "solver/gauge.h"

namespace cellcal {
namespace {

SolveOptions Quiet() {
  SolveOptions o;
  o.threads = 1;
  return o;
}

struct KindError {
  double translation_mm = 0, rotation_deg = 0;  // worst frame of the kind
};

std::map<FrameKind, KindError> WorstByKind(const Truth& truth, const SolveResult& r) {
  std::map<FrameKind, KindError> out;
  for (const FrameError& e : CompareFrames(truth.frames, r.frames)) {
    KindError& k = out[e.kind];
    k.translation_mm = std::max(k.translation_mm, e.translation_error_mm);
    k.rotation_deg = std::max(k.rotation_deg, e.rotation_error_deg);
  }
  return out;
}

class NoiseFree : public ::testing::TestWithParam<std::string> {};

TEST_P(NoiseFree, RecoversTruthFromNoInitialGuess) {
  SimulationOverrides ov;
  ov.pixel_noise_px = 0, ov.robot_noise_mm = 0, ov.robot_noise_deg = 0, ov.marker_noise_mm = 0,
  ov.marker_noise_deg = 0;
  const Simulation sim = Simulate(GetParam(), 8, ov);
  const SolveResult r = SolveBundleAdjustment(sim.dataset, Quiet());
  ASSERT_TRUE(r.usable) << r.termination;
  EXPECT_TRUE(r.dropped_observations.empty());
  const auto errors = CompareFrames(sim.truth.frames, r.frames);
  EXPECT_EQ(errors.size(), r.frames.frames.size()) << "every estimated frame has a truth";
  for (const FrameError& e : errors) {
    EXPECT_LT(e.translation_error_mm, 1e-3) << e.name;  // 1e-6 m
    EXPECT_LT(DegToRad(e.rotation_error_deg), 1e-6) << e.name;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Scenarios,
    NoiseFree,
    ::testing::Values("paper_cell", "eye_in_hand", "eye_to_hand", "multi_camera", "multi_object"));

// Object pose error of the paper cell over seeds 1..20, with and without 5 % outliers.
struct SeedRun {
  double object_mm, object_deg, sigma0;
  size_t injected, caught, false_drops;
};

SeedRun RunPaperCell(uint64_t seed, double outliers) {
  SimulationOverrides ov;
  if (outliers > 0) ov.outliers = outliers;
  const Simulation sim = Simulate("paper_cell", seed, ov);
  const SolveResult r = SolveBundleAdjustment(sim.dataset, Quiet());
  EXPECT_TRUE(r.usable) << "seed " << seed << ": " << r.termination;
  SeedRun run{};
  for (const FrameError& e : CompareFrames(sim.truth.frames, r.frames))
    if (e.kind == FrameKind::kObject)
      run.object_mm = e.translation_error_mm, run.object_deg = e.rotation_error_deg;
  run.sigma0 = r.sigma0;
  std::set<std::tuple<int, std::string, std::string, int>> injected, dropped;
  for (const auto& o : sim.truth.outliers) injected.insert({o.snapshot_id, o.camera, o.target, o.point});
  for (const auto& o : r.dropped_observations) dropped.insert({o.snapshot_id, o.camera, o.target, o.point});
  run.injected = injected.size();
  for (const auto& d : dropped) (injected.count(d) ? run.caught : run.false_drops)++;
  return run;
}

double Rms(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s / v.size());
}

TEST(PaperCell, TwentySeedsConvergeToTheStatisticalLimit) {
  std::vector<double> mm, deg, mm_out, deg_out;
  size_t injected = 0, caught = 0, false_drops = 0;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const SeedRun clean = RunPaperCell(seed, 0);
    mm.push_back(clean.object_mm), deg.push_back(clean.object_deg);
    // Residuals as large as the simulated noise: the a-posteriori sigma0 within 10 % of 1.
    EXPECT_NEAR(clean.sigma0, 1.0, 0.1) << "seed " << seed;
    EXPECT_LT(clean.object_mm, 1.0) << "seed " << seed;
    EXPECT_LT(clean.object_deg, 0.35) << "seed " << seed;
    EXPECT_EQ(clean.false_drops, 0u) << "seed " << seed;
    const SeedRun dirty = RunPaperCell(seed, 0.05);
    mm_out.push_back(dirty.object_mm), deg_out.push_back(dirty.object_deg);
    injected += dirty.injected, caught += dirty.caught, false_drops += dirty.false_drops;
  }
  // The object frame is defined by six markers placed 0.5 mm / 0.3 deg (1 sigma) off their CAD offsets: that,
  // not the solver, bounds the object error (with exact markers it is about 0.1 mm / 0.03 deg).
  EXPECT_LT(Rms(mm), 0.5);
  EXPECT_LT(Rms(deg), 0.15);
  // With 5 % outliers: at most 1.5 times the error, and (nearly) every injected outlier dropped.
  EXPECT_LT(Rms(mm_out), 1.5 * Rms(mm));
  EXPECT_LT(Rms(deg_out), 1.5 * Rms(deg));
  EXPECT_GE(caught, 0.9 * injected);
  EXPECT_LT(false_drops, 0.01 * injected + 5);
  std::printf(
      "object error RMS over 20 seeds: %.3f mm %.3f deg; with 5%% outliers %.3f mm %.3f deg; outliers caught "
      "%zu/%zu, false drops %zu\n",
      Rms(mm), Rms(deg), Rms(mm_out), Rms(deg_out), caught, injected, false_drops);
}

TEST(MultiObject, EveryObjectInEverySessionIncludingTheMovedOne) {
  const Simulation sim = Simulate("multi_object", 4, {});
  const SolveResult r = SolveBundleAdjustment(sim.dataset, Quiet());
  ASSERT_TRUE(r.usable);
  int objects = 0;
  for (const FrameError& e : CompareFrames(sim.truth.frames, r.frames)) {
    if (e.kind != FrameKind::kObject) continue;
    ++objects;
    EXPECT_LT(e.translation_error_mm, 1.5) << e.name;
    EXPECT_LT(e.rotation_error_deg, 0.4) << e.name;
  }
  EXPECT_EQ(objects, 6);  // three objects, two sessions
  const auto worst = WorstByKind(sim.truth, r);
  EXPECT_LT(worst.at(FrameKind::kHandEye).translation_mm, 1.0);
  EXPECT_LT(worst.at(FrameKind::kCamera).translation_mm, 5.0);
}

TEST(MultiCamera, CameraOnlyRigWithAHandHeldBoard) {
  const Simulation sim = Simulate("multi_camera", 4, {});
  const SolveResult r = SolveBundleAdjustment(sim.dataset, Quiet());
  ASSERT_TRUE(r.usable);
  EXPECT_TRUE(r.robot_corrections.empty());
  const auto worst = WorstByKind(sim.truth, r);
  EXPECT_LT(worst.at(FrameKind::kCamera).translation_mm, 5.0);
  EXPECT_LT(worst.at(FrameKind::kCamera).rotation_deg, 0.2);
  EXPECT_LT(worst.at(FrameKind::kBoard).translation_mm, 5.0);
  EXPECT_NEAR(r.sigma0, 1.0, 0.1);
}

// ----- refusals -----

std::string Reasons(const Dataset& d) {
  try {
    SolveBundleAdjustment(d, Quiet());
  } catch (const UnsolvableError& e) {
    return e.what();
  }
  return "";
}

TEST(Refused, DisconnectedCamera) {
  Simulation sim = Simulate("paper_cell", 1, {});
  Dataset& d = sim.dataset;
  // A camera that sees only a board nobody else sees, whose pose is unknown.
  Camera lonely = d.cell.cameras[0];
  lonely.name = "lonely";
  d.cell.cameras.push_back(lonely);
  Target board;
  board.name = "wall_board";
  board.geometry.kind = TargetKind::kChessboard;
  board.geometry.cols = 4, board.geometry.rows = 3, board.geometry.square_m = 0.05;
  d.cell.targets.push_back(board);
  const Pose camera_from_board(QuaternionFromRotationVector({3.0, 0.1, 0.0}),
                               Eigen::Vector3d(-0.05, -0.05, 1.0));
  for (const auto& p : board.geometry.Points()) {
    Eigen::Vector2d uv = Eigen::Vector2d::Zero();
    ASSERT_TRUE(Project(lonely.intrinsics, camera_from_board * p.position_m, &uv));
    d.observations.push_back({0, static_cast<int>(d.cell.cameras.size()) - 1,
                              static_cast<int>(d.cell.targets.size()) - 1, p.id, uv.x(), uv.y()});
  }
  const std::string why = Reasons(d);
  EXPECT_NE(why.find("camera/lonely"), std::string::npos) << why;
  EXPECT_NE(why.find("not connected"), std::string::npos) << why;
}

TEST(Refused, FreeObjectGauge) {
  Simulation sim = Simulate("paper_cell", 1, {});
  for (Target& t : sim.dataset.cell.targets)
    if (t.mount.kind == MountKind::kObject) t.prior = OffsetPrior::kFree, t.mount_from_target.reset();
  const std::string why = Reasons(sim.dataset);
  EXPECT_NE(why.find("object 'box' has a free frame"), std::string::npos) << why;
}

TEST(Refused, SingleSnapshotHandEye) {
  SimulationOverrides ov;
  ov.snapshots = 1;
  const Simulation sim = Simulate("eye_in_hand", 1, ov);
  const std::string why = Reasons(sim.dataset);
  EXPECT_NE(why.find("hand-eye"), std::string::npos) << why;
  EXPECT_NE(why.find("camera/arm"), std::string::npos) << why;
}

TEST(Refused, NoWorldWithoutRobot) {
  Simulation sim = Simulate("multi_camera", 1, {});
  sim.dataset.cell.cameras[0].fixed = false;
  const std::string why = Reasons(sim.dataset);
  EXPECT_NE(why.find("world is not defined"), std::string::npos) << why;
}

TEST(Options, CheckExplainsWhatIsWrong) {
  SolveOptions o;
  EXPECT_EQ(o.Check(), "");
  o.outlier_sigma = 1.0;
  EXPECT_NE(o.Check().find("outlier_sigma"), std::string::npos);
  o = SolveOptions();
  o.max_iterations = 0;
  EXPECT_NE(o.Check().find("max_iterations"), std::string::npos);
  EXPECT_THROW(SolveBundleAdjustment(Simulate("eye_in_hand", 1, {}).dataset, o), InputError);
  o = SolveOptions();
  o.outlier_sigma = std::numeric_limits<double>::infinity();
  EXPECT_NE(o.Check().find("outlier_sigma"), std::string::npos);
  o = SolveOptions();
  o.threads = -1;
  EXPECT_NE(o.Check().find("threads"), std::string::npos);
}

}  // namespace
}  // namespace cellcal

namespace cellcal {
namespace {

// The noise estimation settles by itself on the paper cell, whose robot translation the data barely see
// (its estimate falls slowly; stopped by a cap of 20 steps before): fewer steps than the cap, every group
// confirmed, and then the answer of the declared noise (to the solver's tolerance).
TEST(NoiseEstimation, SettlesBeforeItsCapAndEndsOnTheConfirmedDeclaredNoise) {
  const Simulation sim = Simulate("paper_cell", 1, {});
  const SolveResult estimated = SolveBundleAdjustment(sim.dataset, Quiet());
  ASSERT_TRUE(estimated.usable);
  EXPECT_LT(estimated.variance_iterations, 20);
  for (const NoiseGroupEstimate& g : estimated.noise_estimates) EXPECT_TRUE(g.agrees_with_declared) << g.name;
  SolveOptions declared = Quiet();
  declared.noise = SolveOptions::Noise::kDeclared;
  const SolveResult fixed = SolveBundleAdjustment(sim.dataset, declared);
  ASSERT_TRUE(fixed.usable);
  CovarianceOptions copt;
  const CovarianceReport cov = ComputeCovariance(fixed, copt);
  int compared = 0;
  for (const BlockCovariance& b : cov.blocks) {
    if (b.per_snapshot) continue;
    const Pose& a = estimated.poses[b.frame.index()];
    const Pose& f = fixed.poses[b.frame.index()];
    for (int k = 0; k < 3; ++k)
      EXPECT_LT(std::abs(a.translation[k] - f.translation[k]), 1e-4 * std::sqrt(b.covariance(3 + k, 3 + k)))
          << b.name;
    ++compared;
  }
  EXPECT_GT(compared, 10);
}

// Holding a group as soon as it and where it heads lie within a sigma of its declared value (learn_noise.cc
// EarlyHolds) takes fewer steps to the same answer: on the paper cell and eye_to_hand the same groups end
// held, every static frame within 1e-3 of its sigma of the answer without early holds, in at most half the
// steps.
TEST(NoiseEstimation, EarlyHoldsReachTheSameAnswerInFewerSteps) {
  for (const char* scenario : {"paper_cell", "eye_to_hand"}) {
    const Simulation sim = Simulate(scenario, 1, {});
    // Both re-solved to convergence between steps: without early holds, one iteration between steps lets
    // eye_to_hand's robot rotation (0.020 +- 0.023 deg, the data cannot tell) collapse at its declared value
    // instead of being confirmed there.
    SolveOptions converged = Quiet();
    converged.variance.iterations_between_steps = 0;
    SolveOptions late = converged;
    late.variance.early_holds = false;
    const SolveResult early = SolveBundleAdjustment(sim.dataset, converged);
    const SolveResult slow = SolveBundleAdjustment(sim.dataset, late);
    ASSERT_TRUE(early.usable && slow.usable) << scenario;
    EXPECT_LE(2 * early.variance_iterations, slow.variance_iterations + 1) << scenario;
    ASSERT_EQ(early.noise_estimates.size(), slow.noise_estimates.size());
    for (size_t g = 0; g < early.noise_estimates.size(); ++g) {
      const NoiseGroupEstimate &a = early.noise_estimates[g], &b = slow.noise_estimates[g];
      EXPECT_EQ(a.agrees_with_declared, b.agrees_with_declared) << scenario << " " << a.name;
      EXPECT_NEAR(a.used, b.used, 1e-6 * b.used) << scenario << " " << a.name;
      if (b.estimated_sigma > 0) {
        EXPECT_LT(std::abs(a.estimated - b.estimated), b.estimated_sigma) << scenario << " " << a.name;
      }
    }
    const CovarianceReport cov = ComputeCovariance(slow, CovarianceOptions());
    for (const BlockCovariance& b : cov.blocks) {
      if (b.per_snapshot) continue;
      for (int k = 0; k < 3; ++k)
        EXPECT_LT(std::abs(early.poses[b.frame.index()].translation[k] -
                           slow.poses[b.frame.index()].translation[k]),
                  1e-3 * std::sqrt(b.covariance(3 + k, 3 + k)))
            << scenario << " " << b.name;
    }
  }
}

// One Levenberg-Marquardt iteration between variance steps, then a solve to convergence once they settle: the
// same held groups and steps as re-solving to convergence after every step, the noise within the steps'
// settle tolerance (0.1 of its own sigma), every static frame within 0.05 of its sigma, and fewer iterations
// in all.
TEST(NoiseEstimation, OneIterationBetweenStepsReachesTheConvergedAnswer) {
  for (const char* scenario : {"paper_cell", "eye_to_hand", "eye_in_hand"}) {
    const Simulation sim = Simulate(scenario, 2, {});
    SolveOptions full = Quiet();
    full.variance.iterations_between_steps = 0;
    const SolveResult quick = SolveBundleAdjustment(sim.dataset, Quiet());
    const SolveResult slow = SolveBundleAdjustment(sim.dataset, full);
    ASSERT_TRUE(quick.usable && slow.usable) << scenario;
    EXPECT_EQ(quick.variance_iterations, slow.variance_iterations) << scenario;
    EXPECT_LT(quick.iterations, slow.iterations) << scenario;
    ASSERT_EQ(quick.noise_estimates.size(), slow.noise_estimates.size());
    for (size_t g = 0; g < quick.noise_estimates.size(); ++g) {
      const NoiseGroupEstimate &a = quick.noise_estimates[g], &b = slow.noise_estimates[g];
      EXPECT_EQ(a.agrees_with_declared, b.agrees_with_declared) << scenario << " " << a.name;
      if (b.estimated_sigma > 0) {
        EXPECT_LT(std::abs(a.estimated - b.estimated), 0.1 * b.estimated_sigma) << scenario << " " << a.name;
        EXPECT_LT(std::abs(a.used - b.used), 0.1 * b.estimated_sigma) << scenario << " " << a.name;
      }
    }
    const CovarianceReport cov = ComputeCovariance(slow, CovarianceOptions());
    for (const BlockCovariance& b : cov.blocks) {
      if (b.per_snapshot) continue;
      const Vector6d e = TangentError(slow.poses[b.frame.index()], quick.poses[b.frame.index()]);
      for (int k = 0; k < 6; ++k)
        EXPECT_LT(std::abs(e[k]), 0.05 * std::sqrt(b.covariance(k, k)))
            << scenario << " " << b.name << " " << k;
    }
  }
}

// Intrinsics declared a few pixels off: refined jointly under their prior, they come back towards the truth
// and the object pose error falls back to that of exact intrinsics.
TEST(RefineIntrinsics, RecoversPerturbedIntrinsics) {
  SimulationOverrides ov;
  ov.snapshots = 60;
  const Simulation sim = Simulate("paper_cell", 2, ov);
  Dataset d = sim.dataset;
  const CameraIntrinsics arm_truth = d.cell.cameras[2].intrinsics;
  ASSERT_EQ(d.cell.cameras[2].name, "arm");
  CameraIntrinsics& arm = d.cell.cameras[2].intrinsics;
  arm.fx_px += 6, arm.fy_px += 6, arm.cx_px -= 5, arm.cy_px += 4;
  for (Camera& c : d.cell.cameras)
    c.intrinsics_sigma =
        Camera::IntrinsicsSigma{10.0, 10.0, std::vector<double>(c.intrinsics.distortion.size(), 0.05)};
  SolveOptions opt = Quiet();
  opt.noise = SolveOptions::Noise::kDeclared;  // sigma0 against the declared (true) noise
  const SolveResult fixed = SolveBundleAdjustment(d, opt);
  // With the noise estimated, the wrong intrinsics show as a larger pixel noise of the arm camera instead.
  SolveOptions estimate = Quiet();
  const SolveResult fixed_estimated = SolveBundleAdjustment(d, estimate);
  bool arm_group_seen = false;
  for (const NoiseGroupEstimate& g : fixed_estimated.noise_estimates) {
    if (g.kind != NoiseGroupKind::kCameraPixels || g.camera != 2) continue;
    arm_group_seen = true;
    EXPECT_GT(g.estimated, 1.05 * g.declared);
  }
  EXPECT_TRUE(arm_group_seen);
  opt.refine_intrinsics = true;
  const SolveResult refined = SolveBundleAdjustment(d, opt);
  ASSERT_TRUE(fixed.usable && refined.usable);
  const CameraIntrinsics& got = refined.intrinsics[2];
  EXPECT_LT(std::abs(got.fx_px - arm_truth.fx_px), 1.5);
  EXPECT_LT(std::abs(got.fy_px - arm_truth.fy_px), 1.5);
  EXPECT_LT(std::abs(got.cx_px - arm_truth.cx_px), 2.0);
  EXPECT_LT(std::abs(got.cy_px - arm_truth.cy_px), 2.0);
  EXPECT_TRUE(refined.intrinsics_refined);
  // Wrong intrinsics show in the residuals; refined ones do not.
  EXPECT_GT(fixed.sigma0, 1.05);
  EXPECT_NEAR(refined.sigma0, 1.0, 0.1);
  auto hand_eye_error = [&](const SolveResult& r) {
    for (const FrameError& e : CompareFrames(sim.truth.frames, r.frames))
      if (e.kind == FrameKind::kHandEye) return e.translation_error_mm;
    return -1.0;
  };
  EXPECT_LT(hand_eye_error(refined), hand_eye_error(fixed));
  std::printf("arm fx error %.2f -> %.2f px; hand-eye %.3f -> %.3f mm; sigma0 %.2f -> %.2f\n", 6.0,
              got.fx_px - arm_truth.fx_px, hand_eye_error(fixed), hand_eye_error(refined), fixed.sigma0,
              refined.sigma0);
}

}  // namespace
}  // namespace cellcal

namespace cellcal {
namespace {

// A configured marker that no image shows is left out, not a reason to refuse the cell.
TEST(Unobserved, TargetWithCadPriorThatNoImageShows) {
  Simulation sim = Simulate("paper_cell", 1, {});
  Target extra = sim.dataset.cell.targets[0];
  extra.name = "box_m_hidden";
  extra.geometry.marker_id = 99;
  sim.dataset.cell.targets.push_back(extra);
  const SolveResult r = SolveBundleAdjustment(sim.dataset, Quiet());
  EXPECT_TRUE(r.usable);
  EXPECT_EQ(r.frames.Find("target/box_m_hidden"), nullptr);
}

}  // namespace
}  // namespace cellcal

namespace cellcal {
namespace {

// The same noisy paper cell solved from the truth, from a start perturbed by centimetres and degrees, and
// from no start at all: one minimum, whatever the start.
TEST(Starts, TruthPerturbedAndNoStartReachTheSameMinimum) {
  const Simulation sim = Simulate("paper_cell", 11, {});
  const auto problem = CellProblem::Make(sim.dataset);
  const std::vector<Pose> truth = problem->PosesFrom(sim.truth.frames);
  std::vector<Pose> perturbed = truth;
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 1);
  for (int i = 0; i < problem->num_frames(); ++i) {
    if (problem->frame(FrameId(i)).constant) continue;
    Vector6d e;
    for (int k = 0; k < 3; ++k) e[k] = DegToRad(2.0) * n(rng), e[3 + k] = 0.02 * n(rng);
    perturbed[i] = truth[i] * ExpPose(e);
  }
  const SolveResult from_truth = SolveBundleAdjustment(problem, Quiet(), &truth);
  const SolveResult from_perturbed = SolveBundleAdjustment(problem, Quiet(), &perturbed);
  const SolveResult from_nothing = SolveBundleAdjustment(problem, Quiet());
  ASSERT_TRUE(from_truth.usable && from_perturbed.usable && from_nothing.usable);
  for (int i = 0; i < problem->num_frames(); ++i) {
    for (const SolveResult* r : {&from_perturbed, &from_nothing}) {
      EXPECT_LT((r->poses[i].translation - from_truth.poses[i].translation).norm(), 1e-8)
          << problem->frame(FrameId(i)).name;
      EXPECT_LT(RotationAngle(r->poses[i].rotation.conjugate() * from_truth.poses[i].rotation), 1e-8);
    }
  }
  // And the minimum is near the truth: the object within 1 mm.
  const auto object = problem->ObjectFrame(0, 0);
  ASSERT_TRUE(object.has_value());
  EXPECT_LT((from_nothing.poses[object->index()].translation - truth[object->index()].translation).norm(),
            1e-3);
}

TEST(Starts, AStartOfTheWrongSizeIsRefused) {
  const Simulation sim = Simulate("eye_in_hand", 1, {});
  const auto problem = CellProblem::Make(sim.dataset);
  const std::vector<Pose> too_short(problem->num_frames() - 1);
  EXPECT_THROW(SolveBundleAdjustment(problem, Quiet(), &too_short), InputError);
}

}  // namespace
}  // namespace cellcal

namespace cellcal {
namespace {

// A robot whose reported rotations are exact (a full covariance with zero rotation variance): the solver
// moves the flange translations only, and a per-axis declaration equal to the full covariance gives the same
// answer.
TEST(RobotCovariance, ExactRotationIsHeldAndFullEqualsPerAxis) {
  Simulation sim = Simulate("eye_in_hand", 6, {});
  Dataset per_axis = sim.dataset;
  per_axis.cell.robot.noise_rotation_rad = 0;
  Dataset full = sim.dataset;
  full.cell.robot.noise_covariance = DiagonalPoseCovariance(0.0, full.cell.robot.noise_translation_m);
  const SolveResult a = SolveBundleAdjustment(per_axis, Quiet());
  const SolveResult b = SolveBundleAdjustment(full, Quiet());
  ASSERT_TRUE(a.usable && b.usable);
  for (int k = 0; k < a.problem->num_snapshots(); ++k) {
    const FrameId f = *a.problem->FlangeFrame(k);
    const Pose& measured = *a.problem->frame(f).given;
    EXPECT_LT(RotationAngle(measured.rotation.conjugate() * a.poses[f.index()].rotation), 1e-12)
        << "snapshot " << k;
    EXPECT_LT((a.poses[f.index()].translation - b.poses[f.index()].translation).norm(), 1e-9);
  }
  double moved = 0;
  for (const RobotCorrection& c : a.robot_corrections) moved = std::max(moved, c.translation_mm);
  EXPECT_GT(moved, 0.01);  // the translations were corrected
}

}  // namespace
}  // namespace cellcal
