// Implementation of the structural gauge checks (see gauge.h).
#include "solver/gauge.h"

#include <set>

namespace cellcal {

std::vector<std::string> GaugeProblems(const Dataset& d) {
  const Cell& cell = d.cell;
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
  auto anchored = [&](const Mount& m) {
    for (const Target& t : cell.targets)
      if (t.mount == m && t.prior != OffsetPrior::kFree) return true;
    return false;
  };
  std::set<std::string> observed_mounts;
  std::vector<int> per_camera(cell.cameras.size(), 0);
  for (const Observation& o : d.observations) {
    observed_mounts.insert(cell.targets[o.target].mount.ToString());
    ++per_camera[o.camera];
  }
  for (const std::string& o : cell.objects)
    if (observed_mounts.count("object/" + o) && !anchored(Mount{MountKind::kObject, o}))
      out.push_back(
          "object '" + o +
          "' has a free frame: none of its targets has a CAD offset with offset_prior "
          "(tolerances) or offset_prior: fixed, so its pose and its targets' offsets trade off freely; give "
          "its markers their CAD offsets, or fix one reference target");
  for (const std::string& b : cell.boards)
    if (observed_mounts.count("board/" + b) && !anchored(Mount{MountKind::kBoard, b}))
      out.push_back(
          "board '" + b +
          "' has a free frame: fix its target's offset (offset_prior: fixed, usually the identity)");
  for (size_t c = 0; c < cell.cameras.size(); ++c)
    if (per_camera[c] == 0 && !cell.cameras[c].fixed)
      out.push_back("camera '" + cell.cameras[c].name +
                    "' has no observations: its pose cannot be estimated (remove it "
                    "from cell.yaml or add its detections)");
  return out;
}

}  // namespace cellcal
