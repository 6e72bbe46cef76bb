// The subset a large cell's noise is learned on (solver/subsample.h): what it keeps, and that learning on it
// finds the answer of learning on every snapshot, within a small fraction of each frame's sigma, with the
// learned noise within its own sigma and the outliers of every observation.
#include "solver/subsample.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "io/result_io.h"
#include "io/solve_summary.h"
#include "kept_covariance.h"
#include "problems/simulation/simulator.h"
#include "solver/covariance.h"
#include "solver/solve_cell.h"
#include "test_util.h"

namespace cellcal {
namespace {

TEST(Subsample, KeepsEveryCameraAndFrameAndSpreadsOverTheRun) {
  SimulationOverrides ov;
  ov.snapshots = 600;
  const auto cp = CellProblem::Make(Simulate("large_cell", 3, ov).dataset);
  const SolveOptions opt;
  const Subsample s = ChooseSubsample(*cp, opt);
  ASSERT_TRUE(s.used());
  EXPECT_GE(s.snapshots, opt.subsample.min_snapshots);
  EXPECT_LE(s.snapshots, opt.subsample.max_fraction * cp->num_snapshots());
  EXPECT_EQ(std::count(s.snapshot_in.begin(), s.snapshot_in.end(), 1), s.snapshots);
  std::vector<long> kept(cp->num_cameras(), 0), all(cp->num_cameras(), 0);
  std::vector<int> frame_views(cp->num_frames(), 0), frame_all(cp->num_frames(), 0);
  for (const Image& image : cp->images()) {
    const bool in = s.snapshot_in[image.snapshot];
    for (int i = image.first; i < image.end; ++i) ASSERT_EQ(s.excluded[i], !in);
    all[image.camera] += image.end - image.first;
    if (in) kept[image.camera] += image.end - image.first;
    for (int v = image.first_view; v < image.end_view; ++v) {
      const FrameId f = cp->views()[v].target_chain.frame;  // every marker's offset
      ++frame_all[f.index()];
      if (in) ++frame_views[f.index()];
    }
  }
  for (int c = 0; c < cp->num_cameras(); ++c)
    EXPECT_GE(kept[c], std::min(all[c], opt.subsample.min_corners_per_camera)) << cp->cell().cameras[c].name;
  for (int f = 0; f < cp->num_frames(); ++f)
    if (frame_all[f] > 0 && !cp->frame(FrameId(f)).constant) {
      EXPECT_GE(frame_views[f], std::min(frame_all[f], opt.subsample.min_views_per_frame))
          << cp->frame(FrameId(f)).name;
    }
  // Spread over the run: every quarter holds a fair share of the subset.
  for (int q = 0; q < 4; ++q) {
    const int n = cp->num_snapshots();
    const long in = std::count(s.snapshot_in.begin() + q * n / 4, s.snapshot_in.begin() + (q + 1) * n / 4, 1);
    EXPECT_GE(in, s.snapshots / 5) << "quarter " << q;
  }
  // A small cell, or one turned off: every snapshot.
  EXPECT_FALSE(ChooseSubsample(*CellProblem::Make(Simulate("paper_cell", 3, {}).dataset), opt).used());
  SolveOptions off;
  off.subsample.enabled = false;
  EXPECT_FALSE(ChooseSubsample(*cp, off).used());
}

// The eye-to-hand cell with 160 snapshots, the robot's noise declared three times too small and a camera's
// twice too large, 1 % outliers, learned on a subset of 40 snapshots (the thresholds lowered to fit a test)
// and on every snapshot.
TEST(Subsample, LearningOnASubsetFindsTheAnswerOfEverySnapshot) {
  SimulationOverrides ov;
  ov.snapshots = 160;
  ov.robot_noise_mm = 0.3;
  ov.robot_noise_deg = 0.03;
  ov.outliers = 0.01;
  Dataset d = Simulate("eye_to_hand", 5, ov).dataset;
  d.cell.robot.noise_translation_m = 0.1e-3;
  d.cell.robot.noise_rotation_rad = 0.01 * M_PI / 180.0;
  d.cell.cameras[0].pixel_noise_px *= 2.0;
  const auto cp = CellProblem::Make(std::move(d));
  CellSolveOptions opt;
  opt.solve.threads = 2;
  opt.drop_influence.reset();
  opt.model_check.reset();
  opt.target_scale.reset();
  opt.solve.subsample.min_snapshots = 40;
  opt.solve.subsample.min_corners_per_camera = 1000;
  const CellSolution subset = SolveCell(cp, opt);
  opt.solve.subsample.enabled = false;
  const CellSolution every = SolveCell(cp, opt);
  ASSERT_TRUE(subset.result.learned_on.has_value());
  EXPECT_FALSE(every.result.learned_on.has_value());
  EXPECT_LE(subset.result.learned_on->snapshots, 80);
  EXPECT_EQ(subset.result.learned_on->of_snapshots, 160);
  // Said in the result file and in --json, as the result has it.
  const YAML::Node file = YAML::Load(ResultYamlText(subset.result, "dataset", {}))["noise"]["learned_on"];
  ASSERT_TRUE(file.IsMap());
  EXPECT_EQ(file["snapshots"].as<int>(), subset.result.learned_on->snapshots);
  EXPECT_EQ(file["of_observations"].as<long>(), cp->num_observations());
  const nlohmann::json json = SolveSummaryJson(subset, "dataset", "result.yaml")["noise"]["learned_on"];
  EXPECT_EQ(json["observations"].get<long>(), subset.result.learned_on->observations);
  EXPECT_LT(json["observations"].get<long>(), cp->num_observations());
  // The learned noise within its own (the subset's) sigma of the one learned on everything.
  ASSERT_EQ(subset.result.noise_estimates.size(), every.result.noise_estimates.size());
  for (size_t k = 0; k < every.result.noise_estimates.size(); ++k) {
    const NoiseGroupEstimate &a = every.result.noise_estimates[k], &b = subset.result.noise_estimates[k];
    EXPECT_EQ(a.name, b.name);
    EXPECT_NEAR(b.used, a.used, std::max(1e-12, b.estimated_sigma)) << a.name;
  }
  // The robot's noise was learned (not held at the declared value that is three times too small).
  EXPECT_GT(subset.result.noise.robot_covariance(3, 3), 4.0 * 1e-8);
  // Every frame within a fifth of its sigma; the outliers are those of every observation.
  for (const Frame& f : every.result.frames.frames) {
    if (!f.covariance) continue;
    const Frame* g = subset.result.frames.Find(f.name);
    ASSERT_NE(g, nullptr) << f.name;
    const Vector6d e = TangentError(f.parent_from_frame, g->parent_from_frame);
    for (int i = 0; i < 6; ++i) EXPECT_LE(std::abs(e[i]), 0.1 * std::sqrt((*f.covariance)(i, i))) << f.name;
  }
  ASSERT_EQ(subset.result.dropped.size(), every.result.dropped.size());
  long differ = 0, dropped = 0;
  for (size_t i = 0; i < every.result.dropped.size(); ++i) {
    differ += subset.result.dropped[i] != every.result.dropped[i];
    dropped += every.result.dropped[i];
  }
  EXPECT_GT(dropped, 0);
  EXPECT_LE(differ, dropped / 20 + 1);
  EXPECT_EQ(subset.verdict.rating, every.verdict.rating);
}

// Learned on a subset and finished on every snapshot with every group held, the answer's observability takes
// the normal equations of the last variance step where nothing changed since: the covariance from them is the
// one built afresh from the result.
TEST(Subsample, TheAnswersNormalEquationsAreThoseOfTheAnswer) {
  SimulationOverrides ov;
  ov.snapshots = 160;
  ov.outliers = 0.01;
  const auto cp = CellProblem::Make(Simulate("eye_to_hand", 6, ov).dataset);
  SolveOptions opt;
  opt.threads = 2;
  opt.subsample.min_snapshots = 40;
  opt.subsample.min_corners_per_camera = 1000;
  SolveResult r = SolveBundleAdjustment(cp, opt);
  ASSERT_TRUE(r.learned_on.has_value());
  test::ExpectKeptCovarianceIsFresh(&r, 1e-9);
}

TEST(Subsample, TheFlagTakesAutoOrOff) {
  const std::string ds = std::string(CELLCAL_SOURCE_DIR) + "/datasets/paper_cell";
  const test::TempDir tmp;
  const auto wrong = test::RunCellcal("solve --quiet --learn_on_subset=sometimes --dataset=" + ds +
                                      " --out=" + (tmp / "r.yaml"));
  EXPECT_EQ(wrong.exit_code, 2);
  EXPECT_NE(wrong.err.find("--learn_on_subset=sometimes: expected auto or off"), std::string::npos)
      << wrong.err;
  // A small cell learns on every snapshot either way: no learned_on in --json.
  const auto off = test::RunCellcal("solve --quiet --json --learn_on_subset=off --dataset=" + ds +
                                    " --out=" + (tmp / "r.yaml"));
  ASSERT_EQ(off.exit_code, 0) << off.err;
  EXPECT_EQ(off.out.find("learned_on"), std::string::npos);
  EXPECT_NE(off.out.find("\"noise\""), std::string::npos);
}

}  // namespace
}  // namespace cellcal
