// The subset of snapshots a large cell's noise is learned on (see subsample.h).
#include "solver/subsample.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "solver/clock_offsets.h"

namespace cellcal {
namespace {

// What one snapshot brings: corners per camera and the estimated static frames its views observe.
struct SnapshotContent {
  std::vector<long> corners;  // per camera
  std::vector<int> frames;    // static frames, unique
};

std::vector<SnapshotContent> Contents(const CellProblem& cp) {
  std::vector<SnapshotContent> out(cp.num_snapshots());
  for (SnapshotContent& c : out) c.corners.assign(cp.num_cameras(), 0);
  for (const Image& image : cp.images()) {
    SnapshotContent& c = out[image.snapshot];
    c.corners[image.camera] += image.end - image.first;
    for (int v = image.first_view; v < image.end_view; ++v) {
      const TargetView& view = cp.views()[v];
      for (FrameId f : {view.camera_chain.mount, view.camera_chain.frame, view.target_chain.mount,
                        view.target_chain.frame}) {
        if (f.IsWorld()) continue;
        const FrameInfo& info = cp.frame(f);
        if (!info.per_snapshot() && !info.constant) c.frames.push_back(f.index());
      }
    }
  }
  for (SnapshotContent& c : out) {
    std::sort(c.frames.begin(), c.frames.end());
    c.frames.erase(std::unique(c.frames.begin(), c.frames.end()), c.frames.end());
  }
  return out;
}

// The running totals of the subset against what it must reach.
struct Totals {
  std::vector<long> corners, corners_needed;
  std::vector<int> views, views_needed;  // per frame: snapshots observing it
  int snapshots = 0;
  void Add(const SnapshotContent& c) {
    for (size_t k = 0; k < c.corners.size(); ++k) corners[k] += c.corners[k];
    for (int f : c.frames) ++views[f];
    ++snapshots;
  }
  bool CamerasReached() const {
    for (size_t k = 0; k < corners.size(); ++k)
      if (corners[k] < corners_needed[k]) return false;
    return true;
  }
};

}  // namespace

Subsample ChooseSubsample(const CellProblem& cp, const SolveOptions& opt) {
  const SubsampleOptions& o = opt.subsample;
  const int n = cp.num_snapshots();
  Subsample out;
  if (!o.enabled || n < 2 * o.min_snapshots || ClockModelOf(cp, opt)) return out;
  const std::vector<SnapshotContent> contents = Contents(cp);
  Totals all;
  all.corners.assign(cp.num_cameras(), 0);
  all.views.assign(cp.num_frames(), 0);
  for (const SnapshotContent& c : contents) all.Add(c);
  Totals t;
  t.corners.assign(cp.num_cameras(), 0);
  t.views.assign(cp.num_frames(), 0);
  for (int k = 0; k < cp.num_cameras(); ++k)
    t.corners_needed.push_back(std::min(all.corners[k], o.min_corners_per_camera));
  for (int f = 0; f < cp.num_frames(); ++f)
    t.views_needed.push_back(std::min(all.views[f], o.min_views_per_frame));
  // A golden-ratio sequence: every prefix is spread evenly over the run (and over its slow drifts).
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  auto key = [](int k) { return std::fmod(k * 0.6180339887498949, 1.0); };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key(a) < key(b); });
  std::vector<char> in(n, 0);
  for (int k : order) {
    if (t.snapshots >= o.min_snapshots && t.CamerasReached()) break;
    in[k] = 1;
    t.Add(contents[k]);
  }
  // Frames still seen too rarely: the next snapshots of the sequence that see them.
  for (int f = 0; f < cp.num_frames(); ++f)
    for (size_t i = 0; i < order.size() && t.views[f] < t.views_needed[f]; ++i) {
      const int k = order[i];
      if (in[k] || !std::binary_search(contents[k].frames.begin(), contents[k].frames.end(), f)) continue;
      in[k] = 1;
      t.Add(contents[k]);
    }
  if (t.snapshots > o.max_fraction * n) return out;
  out.snapshot_in = std::move(in);
  out.snapshots = t.snapshots;
  out.excluded.assign(cp.num_observations(), 0);
  for (const Image& image : cp.images())
    for (int i = image.first; i < image.end; ++i) out.excluded[i] = !out.snapshot_in[image.snapshot];
  out.observations = std::count(out.excluded.begin(), out.excluded.end(), 0);
  return out;
}

}  // namespace cellcal
