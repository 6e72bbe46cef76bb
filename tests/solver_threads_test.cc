// The parallel loops of the solver and the localisation (problems/parallel.h under each): each runs on the
// threads its options ask for, a progress callback's exception stops the work and reaches the caller, and the
// answer on one thread is the answer on two, to the last bit.
#include <gtest/gtest.h>

#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "problems/simulation/simulator.h"
#include "solver/bundle_adjustment.h"
#include "solver/cross_validation.h"
#include "solver/initialize.h"
#include "solver/localise/ball_tracking.h"
#include "solver/localise/triangulation.h"
#include "solver/montecarlo.h"

namespace cellcal {
namespace {

MonteCarloOptions SmallMonteCarlo() {
  MonteCarloOptions opt;
  opt.scenario = "eye_in_hand";
  opt.overrides.snapshots = 8;
  opt.trials = 4;
  return opt;
}

TEST(MonteCarloThreads, TrialsRunOnTheThreadsAskedAndAgree) {
  MonteCarloResult results[2];
  for (int threads : {1, 2}) {
    MonteCarloOptions opt = SmallMonteCarlo();
    opt.threads = threads;
    std::mutex m;
    std::set<std::thread::id> seen;
    opt.observe = [&](const Simulation& sim, uint64_t) {
      const std::lock_guard<std::mutex> lock(m);
      seen.insert(std::this_thread::get_id());
      return sim.dataset;
    };
    size_t calls = 0, last_done = 0, last_total = 0;
    opt.progress = [&](size_t done, size_t total) { ++calls, last_done = done, last_total = total; };
    results[threads - 1] = RunMonteCarlo(opt);
    EXPECT_GE(seen.size(), 1u);
    EXPECT_LE(static_cast<int>(seen.size()), threads);
    EXPECT_EQ(calls, 4u);
    EXPECT_EQ(last_done, 4u);
    EXPECT_EQ(last_total, 4u);
  }
  ASSERT_EQ(results[0].failed, 0);
  ASSERT_TRUE(results[0].kinds.count("hand_eye"));
  ASSERT_EQ(results[0].kinds.size(), results[1].kinds.size());
  for (const auto& [kind, s] : results[0].kinds) {
    const KindStatistics& t = results[1].kinds.at(kind);
    EXPECT_EQ(s.anees_per_dof, t.anees_per_dof) << kind;
    EXPECT_EQ(s.rmse_translation_mm, t.rmse_translation_mm) << kind;
    EXPECT_EQ(s.median_rotation_deg, t.median_rotation_deg) << kind;
  }
}

TEST(MonteCarloThreads, AProgressCallbackThatThrowsStopsTheTrials) {
  MonteCarloOptions opt = SmallMonteCarlo();
  opt.threads = 1;
  int observed = 0;
  opt.observe = [&](const Simulation& sim, uint64_t) {
    ++observed;
    return sim.dataset;
  };
  opt.progress = [](size_t, size_t) { throw std::runtime_error("stopped by the caller"); };
  EXPECT_THROW(RunMonteCarlo(opt), std::runtime_error);
  EXPECT_EQ(observed, 1);  // no trial after the one whose progress threw
}

TEST(CrossValidationThreads, FoldsGiveTheSameAnswerOnOneThreadAndTwo) {
  SimulationOverrides overrides;
  overrides.snapshots = 8;
  SolveOptions so;
  so.threads = 1;
  so.noise = SolveOptions::Noise::kDeclared;
  so.check_conventions = false;
  const SolveResult solution = SolveBundleAdjustment(Simulate("eye_in_hand", 3, overrides).dataset, so);
  ASSERT_TRUE(solution.usable);
  CrossValidationOptions one, two;
  one.threads = 1, two.threads = 2;
  const CrossValidationResult a = CrossValidate(solution, one), b = CrossValidate(solution, two);
  EXPECT_EQ(a.folds, 8);
  EXPECT_GT(a.points, 0);
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.failed_folds, b.failed_folds);
  EXPECT_EQ(a.calibration_factor, b.calibration_factor);
  EXPECT_EQ(a.rms_px, b.rms_px);
  ASSERT_EQ(a.snapshots.size(), b.snapshots.size());
  for (size_t k = 0; k < a.snapshots.size(); ++k)
    EXPECT_EQ(a.snapshots[k].calibration_factor, b.snapshots[k].calibration_factor) << k;
}

TEST(InitializeThreads, ImagesMeasureTheSameOnOneThreadAndTwo) {
  SimulationOverrides overrides;
  overrides.snapshots = 8;
  const auto problem = CellProblem::Make(Simulate("paper_cell", 2, overrides).dataset);
  InitOptions one, two;
  one.threads = 1, two.threads = 2;
  const std::vector<PnpMeasurement> a = MeasureImages(*problem, {}, one),
                                    b = MeasureImages(*problem, {}, two);
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].snapshot, b[i].snapshot);
    EXPECT_EQ(a[i].camera, b[i].camera);
    ASSERT_EQ(a[i].camera_from_group.size(), b[i].camera_from_group.size());
    for (size_t s = 0; s < a[i].camera_from_group.size(); ++s) {
      EXPECT_EQ(a[i].camera_from_group[s].translation, b[i].camera_from_group[s].translation);
      EXPECT_EQ(a[i].camera_from_group[s].rotation.coeffs(), b[i].camera_from_group[s].rotation.coeffs());
    }
  }
}

TEST(LocaliseThreads, PointsAreTheSameOnOneThreadAndTwo) {
  const BallTrackingSimulation sim = SimulateBallTracking(5, BallTrackingOptions());
  LocalisationOptions one, two;
  one.threads = 1, two.threads = 2;
  const std::vector<LocalisedPoint> a = Localise(sim.calibration, sim.detections, one),
                                    b = Localise(sim.calibration, sim.detections, two);
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].frame, b[i].frame);
    EXPECT_EQ(a[i].point.position_m, b[i].point.position_m) << a[i].frame;
    EXPECT_EQ(a[i].point.covariance_m2, b[i].point.covariance_m2) << a[i].frame;
  }
}

TEST(LocaliseThreads, BallTrackingMonteCarloIsTheSameOnOneThreadAndTwo) {
  BallTrackingOptions one, two;
  one.threads = 1, two.threads = 2;
  const BallTrackingMonteCarlo a = RunBallTrackingMonteCarlo(one, 3, 7),
                               b = RunBallTrackingMonteCarlo(two, 3, 7);
  EXPECT_GT(a.uncertain_cameras.points, 0);
  EXPECT_EQ(a.known_cameras.points, b.known_cameras.points);
  EXPECT_EQ(a.known_cameras.rmse_mm, b.known_cameras.rmse_mm);
  EXPECT_EQ(a.uncertain_cameras.rmse_mm, b.uncertain_cameras.rmse_mm);
  EXPECT_EQ(a.uncertain_cameras.anees_per_dof, b.uncertain_cameras.anees_per_dof);
}

}  // namespace
}  // namespace cellcal
