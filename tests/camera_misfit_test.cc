// A camera whose model does not fit: one camera of a four-camera rig filming a moving board sees every view
// shifted as a whole (what a clock offset or a rolling shutter does to a moving board, or a wrong intrinsic
// to a part of the image). The learned noise would absorb it as independent pixel noise; the verdict must say
// "not trustworthy" and `solve --strict` must refuse the result, exit 4, writing nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "io/dataset_io.h"
#include "problems/random.h"
#include "problems/simulation/simulator.h"
#include "solver/bundle_adjustment.h"
#include "solver/verdict.h"
#include "test_util.h"

namespace cellcal {
namespace {

// The multi-camera rig with 0.1 px of pixel noise (webcams filming a board close up) and camera `camera`'s
// views shifted by `shift_px` (1-sigma per axis), one shift per view.
Dataset WithShiftedViews(int camera, double shift_px) {
  SimulationOverrides overrides;
  overrides.pixel_noise_px = 0.1;
  Dataset d = Simulate("multi_camera", 3, overrides).dataset;
  Rng rng(11);
  std::map<int, std::pair<double, double>> shift;  // per snapshot
  for (Observation& o : d.observations) {
    if (o.camera != camera) continue;
    if (!shift.count(o.snapshot)) shift[o.snapshot] = {shift_px * rng.Normal(), shift_px * rng.Normal()};
    o.u_px += shift[o.snapshot].first;
    o.v_px += shift[o.snapshot].second;
  }
  return d;
}

TEST(CameraMisfit, ACameraWhoseViewsShareAnErrorIsNotTrustworthyUnlessModelled) {
  SolveOptions options;
  options.threads = 1;
  options.view_effect = SolveOptions::ViewEffect::kOff;
  const SolveResult r = SolveBundleAdjustment(WithShiftedViews(2, 1.5), options);
  ASSERT_TRUE(r.usable) << r.termination;
  const Verdict v = AssessSolution(r, nullptr, nullptr);
  EXPECT_EQ(v.rating, Rating::kNotTrustworthy);
  bool named = false;
  for (const VerdictReason& reason : v.reasons)
    named = named || (reason.severity == Rating::kNotTrustworthy &&
                      reason.finding.find("camera cam_2:") != std::string::npos);
  EXPECT_TRUE(named) << "the misfit camera is not named";
  // Modelled as a per-view effect (the default), the sigmas count the shared error: a caution, still named.
  options.view_effect = SolveOptions::ViewEffect::kAuto;
  const SolveResult modelled = SolveBundleAdjustment(WithShiftedViews(2, 1.5), options);
  ASSERT_TRUE(modelled.usable);
  const Verdict m = AssessSolution(modelled, nullptr, nullptr);
  EXPECT_EQ(m.rating, Rating::kUseWithCaution);
  named = false;
  for (const VerdictReason& reason : m.reasons)
    named = named || (reason.finding.find("camera cam_2:") != std::string::npos &&
                      reason.finding.find("per-view effect") != std::string::npos);
  EXPECT_TRUE(named) << "the modelled camera is not named";
}

TEST(CameraMisfit, TheSameRigWithoutTheSharedErrorIsNot) {
  SolveOptions options;
  options.threads = 1;
  const SolveResult r = SolveBundleAdjustment(WithShiftedViews(2, 0.0), options);
  ASSERT_TRUE(r.usable) << r.termination;
  EXPECT_NE(AssessSolution(r, nullptr, nullptr).rating, Rating::kNotTrustworthy);
}

TEST(CameraMisfit, StrictRefusesANotTrustworthyResultAndWritesNothing) {
  test::TempDir tmp;
  WriteDataset(tmp / "rig", WithShiftedViews(2, 1.5), nullptr);
  const auto strict = test::RunCellcal("solve --quiet --strict --view_effect=off --dataset=" + (tmp / "rig") +
                                       " --out=" + (tmp / "strict.yaml"));
  EXPECT_EQ(strict.exit_code, 4) << strict.err;
  EXPECT_NE(strict.err.find("not trustworthy"), std::string::npos) << strict.err;
  EXPECT_NE(strict.err.find("cam_2"), std::string::npos) << strict.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "strict.yaml"));
  // Without --strict the result is written, with its verdict.
  const auto plain = test::RunCellcal("solve --quiet --view_effect=off --dataset=" + (tmp / "rig") +
                                      " --out=" + (tmp / "plain.yaml"));
  EXPECT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_NE(test::ReadFile(tmp / "plain.yaml").find("not trustworthy"), std::string::npos);
}

}  // namespace
}  // namespace cellcal
