// The weight of what is dropped (solver/drop_influence.h): a coherent misfit, the outer corners of one image
// pushed outwards by seven sigmas (what a lens model that does not fit the image's edge does), is dropped as
// outliers but pulls the hand-eye or the refined intrinsics by more than a sigma, and the verdict says so; a
// single gross point of another image, dropped too, pulls nothing.
#include "solver/drop_influence.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "io/solve_summary.h"
#include "problems/simulation/simulator.h"
#include "solver/solve_cell.h"

namespace cellcal {
namespace {

constexpr double kOuterRadius = 0.45;  // of the half diagonal

double Radius(const CameraIntrinsics& k, const Observation& o) {
  const double hx = 0.5 * k.width_px, hy = 0.5 * k.height_px;
  return std::hypot(o.u_px - hx, o.v_px - hy) / std::hypot(hx, hy);
}

struct Pushed {
  Dataset dataset;
  int misfit_snapshot_id = -1, gross_snapshot_id = -1;
};

// The eye-in-hand set with its declared intrinsics 2 px off (and declared so), the image with the most outer
// corners pushed outwards by `push_px`, and one point of another image moved by 18 px (60 sigmas).
Pushed PushOuterCorners(double push_px) {
  SimulationOverrides overrides;
  overrides.intrinsics_sigma_px = 2.0;
  Pushed p{Simulate("eye_in_hand", 4, overrides).dataset};
  const CameraIntrinsics& k = p.dataset.cell.cameras[0].intrinsics;
  std::map<int, int> outer;  // per snapshot index
  for (const Observation& o : p.dataset.observations) outer[o.snapshot] += Radius(k, o) > kOuterRadius;
  int snapshot = 0;
  for (const auto& [s, n] : outer)
    if (n > outer[snapshot]) snapshot = s;
  bool gross = false;
  for (Observation& o : p.dataset.observations) {
    if (o.snapshot == snapshot && Radius(k, o) > kOuterRadius) {
      const double dx = o.u_px - 0.5 * k.width_px, dy = o.v_px - 0.5 * k.height_px, n = std::hypot(dx, dy);
      o.u_px += push_px * dx / n, o.v_px += push_px * dy / n;
    } else if (!gross && o.snapshot != snapshot && o.snapshot > 5) {
      o.u_px += 18.0;
      gross = true;
      p.gross_snapshot_id = p.dataset.snapshots[o.snapshot].id;
    }
  }
  p.misfit_snapshot_id = p.dataset.snapshots[snapshot].id;
  return p;
}

CellSolution Solve(const Dataset& d) {
  CellSolveOptions opt;
  opt.solve.threads = 1;
  opt.solve.refine_intrinsics = true;
  return SolveCell(CellProblem::Make(d), opt);
}

TEST(DropInfluence, ACoherentMisfitIsNamedAndAGrossPointIsNot) {
  const Pushed p = PushOuterCorners(2.1);
  const CellSolution s = Solve(p.dataset);
  ASSERT_TRUE(s.drops.weighed) << s.drops.note;
  const DroppedSet *misfit = nullptr, *gross = nullptr;
  for (const DroppedSet& d : s.drops.sets) {
    if (d.snapshot_id == p.misfit_snapshot_id) misfit = &d;
    if (d.snapshot_id == p.gross_snapshot_id) gross = &d;
  }
  ASSERT_NE(misfit, nullptr) << "the pushed corners were not dropped: "
                             << s.result.dropped_observations.size() << " dropped, together "
                             << s.drops.all_shift_sigmas << " sigma on " << s.drops.all_moved;
  ASSERT_NE(gross, nullptr) << "the gross point was not dropped";
  EXPECT_GT(misfit->points, 3);
  EXPECT_TRUE(misfit->misfit);
  EXPECT_GT(misfit->shift_sigmas, 1.0);
  // A static estimate (the hand-eye's depth or the refined intrinsics: a radial push is a change of scale).
  EXPECT_TRUE(misfit->moved.rfind("intrinsics/arm.", 0) == 0 || misfit->moved.rfind("camera/arm.", 0) == 0)
      << misfit->moved;
  EXPECT_FALSE(gross->misfit);
  EXPECT_LT(gross->shift_sigmas, 0.3);
  // The verdict names the image and what it pulls.
  bool named = false;
  for (const VerdictReason& r : s.verdict.reasons)
    named =
        named || (r.severity == Rating::kUseWithCaution &&
                  r.finding.find("image arm@" + std::to_string(p.misfit_snapshot_id)) != std::string::npos &&
                  r.finding.find("the model does not fit there") != std::string::npos);
  EXPECT_TRUE(named);
  // And the JSON summary carries the same weights.
  const nlohmann::json j = SolveSummaryJson(s, "dataset", "result.yaml");
  ASSERT_TRUE(j["dropped"].contains("influence"));
  bool in_json = false;
  for (const auto& set : j["dropped"]["influence"]["sets"])
    if (set["snapshot"].get<int>() == p.misfit_snapshot_id) {
      in_json = true;
      EXPECT_TRUE(set["misfit"].get<bool>());
      EXPECT_DOUBLE_EQ(set["shift_sigmas"].get<double>(), misfit->shift_sigmas);
      EXPECT_EQ(set["moved"].get<std::string>(), misfit->moved);
    }
  EXPECT_TRUE(in_json);
  EXPECT_TRUE(j["learned_noise"].is_array());
}

TEST(DropInfluence, NothingDroppedNothingWeighed) {
  const CellSolution s = Solve(Simulate("eye_in_hand", 4, {}).dataset);
  if (s.result.dropped_observations.empty()) {
    EXPECT_FALSE(s.drops.weighed);
    EXPECT_TRUE(s.drops.sets.empty());
  } else {
    // A chance 5-sigma point or two: together they pull nothing past a sigma, so no image is weighed alone.
    EXPECT_LT(s.drops.all_shift_sigmas, 1.0);
    EXPECT_TRUE(s.drops.sets.empty());
  }
}

}  // namespace
}  // namespace cellcal
