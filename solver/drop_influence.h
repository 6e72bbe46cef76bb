// The weight of what the solve dropped as outliers: for each dropped set (the dropped points of one image),
// the shift that taking it back would cause in every static estimate, in that estimate's own sigma, from one
// Gauss-Newton step at the solution (with the information of the points kept) with the set's rows under a
// Cauchy loss of scale outlier_sigma (so that a gross outlier weighs almost nothing and a region the model
// misfits, a few sigmas off in a coherent pattern, weighs what it pulls). A set that moves anything by more
// than a sigma is model misfit, not an outlier: the verdict says where and what would cure it.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "solver/solve_result.h"

namespace cellcal {

struct DropInfluenceOptions {
  double misfit_shift_sigmas = 1.0;  // a set that moves an estimate further than this is misfit
  int max_sets = 200;                // images weighed one by one (the largest sets first)
  int threads = 0;
  std::string Check() const;
};

struct DroppedSet {
  int snapshot_id = 0;
  std::string camera;
  int points = 0;
  double shift_sigmas = 0;  // the largest shift of a static estimate, in its sigma
  std::string moved;        // which: "camera/arm.tz", "intrinsics/cam_0.cy"
  bool misfit = false;
  bool whole_image = false;  // every point of the image was dropped
  bool at_edge = false;      // the points lie, on average, past kEdgeRadius of the way to the image corners
};

constexpr double kEdgeRadius = 0.7;

struct DropInfluence {
  bool weighed = false;         // false: nothing dropped, or not computable (then `note` says why)
  double all_shift_sigmas = 0;  // every dropped point taken back at once
  std::string all_moved;
  std::vector<DroppedSet> sets;  // one per image weighed
  int sets_not_weighed = 0;      // beyond max_sets
  std::string note;
  int misfits() const;
};

// `at_answer`: the normal equations the solve built at its answer (SolveResult::normal_equations), taken
// instead of building them again where the solve had no robust loss.
DropInfluence WeighDrops(const SolveResult& result,
                         const DropInfluenceOptions& options,
                         std::shared_ptr<NormalEquations> at_answer = nullptr);

}  // namespace cellcal
