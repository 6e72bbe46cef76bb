// Implementation of FramePoses and ReprojectionResiduals (see frame_poses.h).
#include "solver/frame_poses.h"

#include <limits>
#include <set>
#include <stdexcept>

namespace cellcal {

FramePoses::FramePoses(const Dataset& dataset, const FrameSet& frames) : dataset_(dataset) {
  for (const Frame& f : frames.frames) poses_[f.name] = f.parent_from_frame;
  // Check every frame the observations need, so that a lookup never fails later.
  std::set<std::string> missing;
  auto need = [&](const std::string& name) {
    if (!poses_.count(name)) missing.insert(name);
  };
  auto need_mount = [&](const Mount& m, int k) {
    const std::string name = MountFrameName(m, dataset, k);
    if (!name.empty()) need(name);
  };
  for (const Observation& o : dataset.observations) {
    const Camera& c = dataset.cell.cameras[o.camera];
    const Target& t = dataset.cell.targets[o.target];
    need(CameraFrameName(c.name));
    need(TargetFrameName(t.name));
    need_mount(c.mount, o.snapshot);
    need_mount(t.mount, o.snapshot);
  }
  if (!missing.empty()) {
    std::string msg =
        "frame set lacks " + std::to_string(missing.size()) + " frame(s) the observations need:";
    int shown = 0;
    for (const auto& m : missing) {
      if (shown++ == 10) {
        msg += " ...";
        break;
      }
      msg += " " + m;
    }
    throw std::invalid_argument(msg);
  }
}

const Pose& FramePoses::Get(const std::string& name) const {
  auto it = poses_.find(name);
  if (it == poses_.end()) throw std::invalid_argument("frame set lacks frame " + name);
  return it->second;
}

Pose FramePoses::WorldFromMount(const Mount& m, int k) const {
  const std::string name = MountFrameName(m, dataset_, k);
  return name.empty() ? Pose::Identity() : Get(name);
}

Pose FramePoses::WorldFromCamera(int camera, int k) const {
  const Camera& c = dataset_.cell.cameras[camera];
  return WorldFromMount(c.mount, k) * Get(CameraFrameName(c.name));
}

Pose FramePoses::WorldFromTarget(int target, int k) const {
  const Target& t = dataset_.cell.targets[target];
  return WorldFromMount(t.mount, k) * Get(TargetFrameName(t.name));
}

std::vector<Eigen::Vector2d> ReprojectionResiduals(const Dataset& dataset, const FramePoses& poses) {
  // Point positions per target, by id.
  std::vector<std::unordered_map<int, Eigen::Vector3d>> points(dataset.cell.targets.size());
  for (size_t t = 0; t < dataset.cell.targets.size(); ++t)
    for (const TargetPoint& p : dataset.cell.targets[t].geometry.Points()) points[t][p.id] = p.position_m;

  std::vector<Eigen::Vector2d> out;
  out.reserve(dataset.observations.size());
  // Observations come grouped by image; cache the chain of the last (snapshot, camera, target).
  int last_k = -1, last_c = -1, last_t = -1;
  Pose camera_from_target;
  for (const Observation& o : dataset.observations) {
    if (o.snapshot != last_k || o.camera != last_c || o.target != last_t) {
      camera_from_target =
          poses.WorldFromCamera(o.camera, o.snapshot).Inverse() * poses.WorldFromTarget(o.target, o.snapshot);
      last_k = o.snapshot, last_c = o.camera, last_t = o.target;
    }
    const auto it = points[o.target].find(o.point);
    Eigen::Vector2d uv;
    if (it == points[o.target].end() ||
        !Project(dataset.cell.cameras[o.camera].intrinsics, camera_from_target * it->second, &uv)) {
      const double nan = std::numeric_limits<double>::quiet_NaN();
      out.emplace_back(nan, nan);
      continue;
    }
    out.emplace_back(o.u_px - uv[0], o.v_px - uv[1]);
  }
  return out;
}

}  // namespace cellcal
