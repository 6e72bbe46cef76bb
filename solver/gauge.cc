// Implementation of the structural gauge checks (see gauge.h).
#include "solver/gauge.h"

namespace cellcal {

std::vector<std::string> GaugeProblems(const CellProblem& cp) {
  const Cell& cell = cp.cell();
  std::vector<std::string> out;
  bool world_defined = cell.robot.present;
  for (const Camera& c : cell.cameras)
    world_defined = world_defined || (c.fixed && c.mount.kind == MountKind::kWorld);
  for (const Target& t : cell.targets)
    world_defined = world_defined || (t.prior == OffsetPrior::kFixed && t.mount.kind == MountKind::kWorld);
  if (!world_defined)
    out.push_back(
        "world is not defined: without a robot, fix one camera (fixed: true with its extrinsics, e.g. the "
        "identity to make it the world frame) or one world target (offset_prior: fixed)");
  // Objects and boards that are observed, and whether one of their targets anchors their frame.
  std::vector<bool> object_seen(cell.objects.size(), false), board_seen(cell.boards.size(), false);
  std::vector<bool> object_anchored(cell.objects.size(), false), board_anchored(cell.boards.size(), false);
  std::vector<long> per_camera(cell.cameras.size(), 0);
  for (const TargetView& v : cp.views()) {
    const Mount& m = cell.targets[v.target].mount;
    if (m.kind == MountKind::kObject) object_seen[cp.MountIndex(m)] = true;
    if (m.kind == MountKind::kBoard) board_seen[cp.MountIndex(m)] = true;
    per_camera[cp.images()[v.image].camera] += v.size();
  }
  for (const Target& t : cell.targets) {
    if (t.prior == OffsetPrior::kFree) continue;
    if (t.mount.kind == MountKind::kObject) object_anchored[cp.MountIndex(t.mount)] = true;
    if (t.mount.kind == MountKind::kBoard) board_anchored[cp.MountIndex(t.mount)] = true;
  }
  for (size_t o = 0; o < cell.objects.size(); ++o)
    if (object_seen[o] && !object_anchored[o])
      out.push_back(
          "object '" + cell.objects[o] +
          "' has a free frame: none of its targets has a CAD offset with offset_prior (tolerances) or "
          "offset_prior: fixed, so its pose and its targets' offsets trade off freely; give its markers "
          "their CAD offsets, or fix one reference target");
  for (size_t b = 0; b < cell.boards.size(); ++b)
    if (board_seen[b] && !board_anchored[b])
      out.push_back(
          "board '" + cell.boards[b] +
          "' has a free frame: fix its target's offset (offset_prior: fixed, usually the identity)");
  for (size_t c = 0; c < cell.cameras.size(); ++c)
    if (per_camera[c] == 0 && !cell.cameras[c].fixed)
      out.push_back(
          "camera '" + cell.cameras[c].name +
          "' has no observations: its pose cannot be estimated (remove it from cell.yaml or add its "
          "detections)");
  return out;
}

}  // namespace cellcal
