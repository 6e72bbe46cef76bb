// Implementation of the statistics of a solution (see result_statistics.h).
#include "solver/result_statistics.h"

#include <cmath>

#include "solver/model_residuals.h"

namespace cellcal {
namespace {

void Accumulate(ResidualStats* s, const Eigen::Vector2d& r) {
  s->points += 1;
  s->rms_px += r.squaredNorm();
}
void Finish(ResidualStats* s) { s->rms_px = s->points ? std::sqrt(s->rms_px / (2.0 * s->points)) : 0.0; }

// Statistics, dropped observations and robot corrections of the final values, labelled for output.
void Describe(const CellProblem& cp, SolveResult* r) {
  const Cell& cell = cp.cell();
  r->frames = cp.ToFrameSet(r->poses);
  const auto errors = ModelReprojectionErrors(cp, r->parameters, r->intrinsics, false);
  for (int i = 0; i < cp.num_observations(); ++i) {
    const Observation& o = cp.observations()[i];
    const int id = cp.dataset().snapshots[o.snapshot].id;
    if (r->dropped[i]) {
      const double e = errors[i].norm();
      r->dropped_observations.push_back({id, cell.cameras[o.camera].name, cell.targets[o.target].name,
                                         o.point, std::isfinite(e) ? e : -1.0});
      continue;
    }
    Accumulate(&r->per_camera[cell.cameras[o.camera].name], errors[i]);
    Accumulate(&r->per_target[cell.targets[o.target].name], errors[i]);
    Accumulate(&r->per_snapshot[id], errors[i]);
    Accumulate(&r->overall, errors[i]);
  }
  for (auto& [k, s] : r->per_camera) Finish(&s);
  for (auto& [k, s] : r->per_target) Finish(&s);
  for (auto& [k, s] : r->per_snapshot) Finish(&s);
  Finish(&r->overall);
  for (int k = 0; k < cp.num_snapshots(); ++k) {
    const auto flange = cp.FlangeFrame(k);
    if (!flange) continue;
    const Vector6d e = LogPose(cp.frame(*flange).given->Inverse() * r->poses[flange->index()]);
    r->robot_corrections.push_back(
        {cp.dataset().snapshots[k].id, e.tail<3>().norm() * 1e3, RadToDeg(e.head<3>().norm())});
  }
}

// Every image and every snapshot all of whose points were dropped.
void DescribeDrops(const CellProblem& cp, SolveResult* r) {
  std::vector<long> kept_per_snapshot(cp.num_snapshots(), 0), seen_per_snapshot(cp.num_snapshots(), 0);
  long total = 0;
  for (const Image& image : cp.images()) {
    long kept = 0;
    for (int i = image.first; i < image.end; ++i) kept += !r->dropped[i];
    kept_per_snapshot[image.snapshot] += kept;
    seen_per_snapshot[image.snapshot] += image.end - image.first;
    if (kept == 0)
      r->dropped_images.emplace_back(cp.dataset().snapshots[image.snapshot].id,
                                     cp.cell().cameras[image.camera].name);
  }
  for (int k = 0; k < cp.num_snapshots(); ++k) {
    if (seen_per_snapshot[k] > 0 && kept_per_snapshot[k] == 0)
      r->dropped_snapshots.push_back(cp.dataset().snapshots[k].id);
    total += seen_per_snapshot[k] - kept_per_snapshot[k];
  }
  r->dropped_fraction = cp.num_observations() ? static_cast<double>(total) / cp.num_observations() : 0.0;
}

}  // namespace

void DescribeSolution(const CellProblem& cp, SolveResult* r) {
  Describe(cp, r);
  DescribeDrops(cp, r);
}

}  // namespace cellcal
