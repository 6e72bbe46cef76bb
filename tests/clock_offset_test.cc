// Cameras without a common trigger filming a moving board (the simulator's multi_camera_unsync: cameras 1-3
// see each snapshot 10, 25 and 40 ms after camera 0). The snapshots' times come in through snapshots.csv's
// time_s column; the solve must recover each offset within 2 of its sigmas and leave the cameras' poses
// within theirs, the model without offsets must not, and the command line must report them.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "io/dataset_io.h"
#include "problems/simulation/simulator.h"
#include "solver/bundle_adjustment.h"
#include "solver/clock_offsets.h"
#include "solver/covariance.h"
#include "solver/montecarlo.h"
#include "solver/verdict.h"
#include "test_util.h"

namespace cellcal {
namespace {

const double kTrueOffsetS[] = {0.0, 0.010, 0.025, 0.040};

SolveOptions Options(SolveOptions::ClockOffsets clock) {
  SolveOptions o;
  o.threads = 1;
  o.check_conventions = false;
  o.clock_offsets = clock;
  return o;
}

TEST(ClockOffsets, RecoveredWithinTwoSigmasFromTheBoardsMotion) {
  for (uint64_t seed : {1, 2, 3}) {
    const Simulation sim = Simulate("multi_camera_unsync", seed, {});
    const auto cp = CellProblem::Make(sim.dataset);
    const SolveResult r = SolveBundleAdjustment(cp, Options(SolveOptions::ClockOffsets::kAuto));
    ASSERT_TRUE(r.usable);
    const CovarianceReport cov = ComputeCovariance(r, {});
    const std::vector<ClockOffsetEstimate> offsets = ClockOffsetEstimates(*cp, r.parameters, &cov);
    ASSERT_EQ(offsets.size(), 4u) << "seed " << seed << ": the reference (its line time) and three offsets";
    for (const ClockOffsetEstimate& e : offsets) {
      EXPECT_EQ(e.reference, 0);
      EXPECT_NEAR(e.line_time, 0.0, 3 * e.line_time_sigma) << "no rolling shutter";
      if (e.camera == e.reference) continue;
      EXPECT_FALSE(e.by_index);
      ASSERT_TRUE(std::isfinite(e.sigma));
      EXPECT_LT(e.sigma, 0.005) << "a few ms: the board moves 0.2-0.5 m/s";
      EXPECT_NEAR(e.offset, kTrueOffsetS[e.camera], 2 * e.sigma) << "seed " << seed << " camera " << e.camera;
    }
  }
}

TEST(ClockOffsets, WithoutThemTheCamerasAreFarBeyondTheirSigmas) {
  const Simulation sim = Simulate("multi_camera_unsync", 1, {});
  const auto cp = CellProblem::Make(sim.dataset);
  const std::vector<Pose> truth = cp->PosesFrom(sim.truth.frames);
  double with = 0, without = 0;
  for (const auto mode : {SolveOptions::ClockOffsets::kAuto, SolveOptions::ClockOffsets::kOff}) {
    SolveOptions o = Options(mode);
    o.view_effect = SolveOptions::ViewEffect::kOff;
    const SolveResult r = SolveBundleAdjustment(cp, o);
    ASSERT_TRUE(r.usable);
    const CovarianceReport cov = ComputeCovariance(r, {});
    double nees = 0;
    for (int c = 1; c < 4; ++c) {
      const FrameId f = cp->CameraFrame(c);
      nees += *Nees(TangentError(truth[f.index()], r.poses[f.index()]), cov.Find(f)->covariance) / 18.0;
    }
    (mode == SolveOptions::ClockOffsets::kAuto ? with : without) = nees;
  }
  EXPECT_LT(with, 3.0);
  EXPECT_GT(without, 10.0);
}

TEST(ClockOffsets, NoTimesNoOffsetsUnlessPairedByIndex) {
  SimulationOverrides overrides;
  Dataset d = Simulate("multi_camera_unsync", 1, overrides).dataset;
  for (Snapshot& s : d.snapshots) s.time_s.reset();
  const auto cp = CellProblem::Make(d);
  EXPECT_FALSE(ClockModelOf(*cp, Options(SolveOptions::ClockOffsets::kAuto)));
  const auto by_index = ClockModelOf(*cp, Options(SolveOptions::ClockOffsets::kOn));
  ASSERT_TRUE(by_index);
  EXPECT_TRUE(by_index->by_index);
  EXPECT_EQ(by_index->reference, 0);
  EXPECT_EQ(by_index->cameras, (std::vector<int>{1, 2, 3}));
  // The snapshot ids are frames 0.2 s apart: paired by index, the offsets come out in intervals.
  const SolveResult r = SolveBundleAdjustment(cp, Options(SolveOptions::ClockOffsets::kOn));
  ASSERT_TRUE(r.usable);
  const CovarianceReport cov = ComputeCovariance(r, {});
  for (const ClockOffsetEstimate& e : ClockOffsetEstimates(*cp, r.parameters, &cov))
    EXPECT_NEAR(e.offset * 0.2, kTrueOffsetS[e.camera], 2 * e.sigma * 0.2) << e.camera;
}

TEST(ClockOffsets, TheSnapshotTimesRoundTripThroughTheFiles) {
  test::TempDir tmp;
  const Simulation sim = Simulate("multi_camera_unsync", 1, {});
  WriteDataset(tmp / "rig", sim.dataset, &sim.truth);
  const Dataset back = ReadDataset(tmp / "rig");
  ASSERT_EQ(back.snapshots.size(), sim.dataset.snapshots.size());
  for (size_t k = 0; k < back.snapshots.size(); ++k) {
    ASSERT_TRUE(back.snapshots[k].time_s);
    EXPECT_NEAR(*back.snapshots[k].time_s, *sim.dataset.snapshots[k].time_s, 1e-9);
  }
  // A time that is not a number is refused, naming the file, the line and the column.
  ASSERT_TRUE(test::EditFile(tmp / "rig/snapshots.csv", "\n2,session_0,0.4\n", "\n2,session_0,soon\n"));
  const auto bad = test::RunCellcal("validate --dataset=" + (tmp / "rig"));
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("snapshots.csv:"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("time_s"), std::string::npos) << bad.err;
}

TEST(ClockOffsets, SolveReportsThemInTextAndJson) {
  test::TempDir tmp;
  ASSERT_EQ(
      test::RunCellcal("simulate --scenario=multi_camera_unsync --seed=2 --out=" + (tmp / "rig")).exit_code,
      0);
  const auto json =
      test::RunCellcal("solve --quiet --json --dataset=" + (tmp / "rig") + " --out=" + (tmp / "r.yaml"));
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const nlohmann::json j = nlohmann::json::parse(json.out);
  // The reference camera first (its line time alone), then the others.
  ASSERT_EQ(j["clock_offsets"].size(), 4u);
  EXPECT_EQ(j["clock_offsets"][0]["camera"], "cam_0");
  for (const auto& e : j["clock_offsets"]) {
    EXPECT_EQ(e["unit"], "s");
    EXPECT_EQ(e["reference"], "cam_0");
    const int c = e["camera"].get<std::string>().back() - '0';
    EXPECT_NEAR(e["offset"].get<double>(), kTrueOffsetS[c], 3 * e["sigma"].get<double>() + 1e-12);
    EXPECT_NEAR(e["line_time"].get<double>(), 0.0, 3 * e["line_time_sigma"].get<double>())
        << "no rolling shutter";
  }
  EXPECT_TRUE(j.contains("residual_structure"));
  const auto off = test::RunCellcal("solve --quiet --json --clock_offsets=off --dataset=" + (tmp / "rig") +
                                    " --out=" + (tmp / "r0.yaml"));
  ASSERT_EQ(off.exit_code, 0) << off.err;
  EXPECT_TRUE(nlohmann::json::parse(off.out)["clock_offsets"].empty());
  const auto text =
      test::RunCellcal("solve --quiet --dataset=" + (tmp / "rig") + " --out=" + (tmp / "r.yaml"));
  EXPECT_NE(text.out.find("clock offsets"), std::string::npos) << text.out;
  const auto wrong = test::RunCellcal("solve --quiet --clock_offsets=maybe --dataset=" + (tmp / "rig") +
                                      " --out=" + (tmp / "r1.yaml"));
  EXPECT_EQ(wrong.exit_code, 2);
  EXPECT_NE(wrong.err.find("--clock_offsets=maybe"), std::string::npos) << wrong.err;
}

// A rolling shutter of 30 us per row (multi_camera_rolling, cameras in sync): every camera's line time
// recovered within 2 of its sigmas, and named by the verdict.
TEST(RollingShutter, TheLineTimeIsRecoveredAndNamed) {
  const Simulation sim = Simulate("multi_camera_rolling", 1, {});
  const auto cp = CellProblem::Make(sim.dataset);
  const SolveResult r = SolveBundleAdjustment(cp, Options(SolveOptions::ClockOffsets::kAuto));
  ASSERT_TRUE(r.usable);
  const CovarianceReport cov = ComputeCovariance(r, {});
  const std::vector<ClockOffsetEstimate> offsets = ClockOffsetEstimates(*cp, r.parameters, &cov);
  ASSERT_EQ(offsets.size(), 4u);
  for (const ClockOffsetEstimate& e : offsets) {
    EXPECT_NEAR(e.line_time, 30e-6, 2 * e.line_time_sigma) << "camera " << e.camera;
    if (e.camera != e.reference) {
      EXPECT_NEAR(e.offset, 0.0, 2 * e.sigma) << "camera " << e.camera;
    }
  }
  const Verdict v = AssessSolution(r, &cov, nullptr);
  int named = 0;
  for (const VerdictReason& reason : v.reasons)
    named += reason.finding.find("rolling shutter") != std::string::npos;
  EXPECT_GE(named, 3);
}

// 100 trials each of the unsynchronised and the rolling-shutter rig: the cameras' ANEES in its 99 % band.
class SlowClockStudy : public ::testing::TestWithParam<const char*> {};

TEST_P(SlowClockStudy, HundredTrialsMatchTheCovariance) {
  MonteCarloOptions opt;
  opt.scenario = GetParam();
  opt.trials = 100;
  const MonteCarloResult r = RunMonteCarlo(opt);
  EXPECT_EQ(r.failed, 0);
  ASSERT_TRUE(r.kinds.count("camera"));
  const auto& s = r.kinds.at("camera");
  // The 99 % band of 300 samples of 6 dof: about +-0.086 (the reported 95 % one is +-0.065).
  EXPECT_GT(s.anees_per_dof, 1 - 1.33 * (1 - s.anees_low));
  EXPECT_LT(s.anees_per_dof, 1 + 1.33 * (s.anees_high - 1));
}

INSTANTIATE_TEST_SUITE_P(Slow,
                         SlowClockStudy,
                         ::testing::Values("multi_camera_unsync", "multi_camera_rolling"));

}  // namespace
}  // namespace cellcal
