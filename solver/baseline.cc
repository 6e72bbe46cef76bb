// Implementation of the averaging baseline (see baseline.h).
#include "solver/baseline.h"

#include <cmath>
#include <set>
#include <stdexcept>

#include "solver/closed_form.h"

namespace cellcal {
namespace {

PoseSpread Spread(const std::vector<Pose>& samples, const Pose& mean) {
  PoseSpread s;
  s.samples = static_cast<int>(samples.size());
  if (samples.size() < 2) return s;
  Eigen::Vector3d var = Eigen::Vector3d::Zero();
  double r2 = 0;
  for (const Pose& p : samples) {
    var += (p.translation - mean.translation).cwiseAbs2();
    r2 += std::pow(RotationAngle(mean.rotation.conjugate() * p.rotation), 2);
  }
  s.translation_std_mm = (var / (samples.size() - 1)).cwiseSqrt() * 1e3;
  s.rotation_rms_deg = RadToDeg(std::sqrt(r2 / samples.size()));
  return s;
}

// Pairs of (base_from_gripper, camera_from_target) per key; the key with the most snapshots.
template <typename Key>
const std::pair<std::vector<Pose>, std::vector<Pose>>* LongestChain(
    const std::map<Key, std::pair<std::vector<Pose>, std::vector<Pose>>>& chains, Key* key) {
  const std::pair<std::vector<Pose>, std::vector<Pose>>* best = nullptr;
  for (const auto& [k, ch] : chains)
    if (!best || ch.first.size() > best->first.size()) best = &ch, *key = k;
  return best;
}

// Observations of one image, grouped by target: points in the target frame and pixels.
struct ImageTargets {
  std::map<int, std::pair<std::vector<Eigen::Vector3d>, std::vector<Eigen::Vector2d>>> by_target;
};

}  // namespace

BaselineResult RunBaseline(const Dataset& d, const BaselineOptions& opt) {
  const Cell& cell = d.cell;
  if (!cell.robot.present)
    throw std::invalid_argument("the averaging baseline needs robot poses (the paper's cell has a robot)");
  BaselineResult out;
  std::vector<std::map<int, Eigen::Vector3d>> points(cell.targets.size());
  for (size_t t = 0; t < cell.targets.size(); ++t)
    for (const auto& p : cell.targets[t].geometry.Points()) points[t][p.id] = p.position_m;
  // Images: (snapshot, camera) -> targets.
  std::map<std::pair<int, int>, ImageTargets> images;
  for (const Observation& o : d.observations) {
    auto& e = images[{o.snapshot, o.camera}].by_target[o.target];
    e.first.push_back(points[o.target].at(o.point));
    e.second.emplace_back(o.u_px, o.v_px);
  }
  auto is_object_marker = [&](int t) {
    return cell.targets[t].mount.kind == MountKind::kObject && cell.targets[t].mount_from_target.has_value();
  };
  // All markers of each object seen in one image, their corners in the object frame through the CAD offsets.
  auto by_object_of = [&](const ImageTargets& img) {
    std::map<std::string, std::pair<std::vector<Eigen::Vector3d>, std::vector<Eigen::Vector2d>>> by_object;
    for (const auto& [t, pts] : img.by_target) {
      if (!is_object_marker(t)) continue;
      auto& e = by_object[cell.targets[t].mount.name];
      for (size_t i = 0; i < pts.first.size(); ++i)
        e.first.push_back(*cell.targets[t].mount_from_target * pts.first[i]),
            e.second.push_back(pts.second[i]);
    }
    return by_object;
  };
  // camera_from_object measurements of one image: per marker, or one PnP over all markers of each object.
  auto object_poses = [&](const CameraIntrinsics& in, const ImageTargets& img) {
    std::vector<std::pair<std::string, Pose>> out_poses;  // object name -> camera_from_object
    if (opt.method == BaselineOptions::Method::kPerMarker) {
      for (const auto& [t, pts] : img.by_target) {
        if (!is_object_marker(t)) continue;
        const auto sols = SolvePnp(in, pts.first, pts.second);
        if (sols.empty()) continue;
        out_poses.emplace_back(cell.targets[t].mount.name,
                               sols[0].first * cell.targets[t].mount_from_target->Inverse());
      }
    } else {
      const auto by_object = by_object_of(img);
      for (const auto& [o, pts] : by_object) {
        const auto sols = SolvePnp(in, pts.first, pts.second);
        if (!sols.empty()) out_poses.emplace_back(o, sols[0].first);
      }
    }
    return out_poses;
  };
  std::map<std::string, Pose> camera_pose;  // camera frame -> mount_from_camera
  // 1. Global cameras: eye-to-hand on the tool target (a free target on the flange).
  for (size_t c = 0; c < cell.cameras.size(); ++c) {
    const Camera& cam = cell.cameras[c];
    if (cam.mount.kind != MountKind::kWorld) continue;
    if (cam.fixed) {
      camera_pose[CameraFrameName(cam.name)] = *cam.mount_from_camera;
      continue;
    }
    std::map<int, std::pair<std::vector<Pose>, std::vector<Pose>>>
        chains;  // tool target -> (flange_from_world, camera_from_tool)
    for (const auto& [key, img] : images) {
      if (key.second != static_cast<int>(c)) continue;
      for (const auto& [t, pts] : img.by_target) {
        if (cell.targets[t].mount.kind != MountKind::kFlange) continue;
        const auto sols = SolvePnp(cam.intrinsics, pts.first, pts.second);
        if (sols.empty()) continue;
        chains[t].first.push_back(d.snapshots[key.first].measured_world_from_flange->Inverse());
        chains[t].second.push_back(sols[0].first);
      }
    }
    int best_t = -1;
    const auto* best = LongestChain(chains, &best_t);
    Pose x;
    if (!best || best->first.size() < 3 || !ClosedFormHandEye(best->first, best->second, &x)) {
      out.notes.push_back("camera/" + cam.name +
                          ": fewer than 3 views of the tool target, no eye-to-hand calibration");
      continue;
    }
    camera_pose[CameraFrameName(cam.name)] = x;
    out.frames.frames.push_back({CameraFrameName(cam.name), FrameKind::kCamera, "world", x, std::nullopt});
    // The tool target's offset, averaged: flange_from_world * world_from_camera * camera_from_tool.
    const std::string tf = TargetFrameName(cell.targets[best_t].name);
    if (!out.frames.Find(tf)) {
      std::vector<Pose> samples;
      for (size_t i = 0; i < best->first.size(); ++i) samples.push_back(best->first[i] * x * best->second[i]);
      const Pose mean = MeanPose(samples);
      out.frames.frames.push_back({tf, FrameKind::kTarget, "flange", mean, std::nullopt});
      out.spread[tf] = Spread(samples, mean);
    }
  }
  // 2. Arm cameras: hand-eye by calibrateHandEye on the object (per image PnP of its markers), per session.
  for (size_t c = 0; c < cell.cameras.size(); ++c) {
    const Camera& cam = cell.cameras[c];
    if (cam.mount.kind != MountKind::kFlange) continue;
    std::map<std::string, std::pair<std::vector<Pose>, std::vector<Pose>>>
        chains;  // object@session -> (world_from_flange, camera_from_object)
    for (const auto& [key, img] : images) {
      if (key.second != static_cast<int>(c)) continue;
      const auto by_object = by_object_of(img);
      for (const auto& [o, pts] : by_object) {
        const auto sols = SolvePnp(cam.intrinsics, pts.first, pts.second);
        if (sols.empty()) continue;
        auto& ch = chains[ObjectFrameName(o, cell.sessions[d.snapshots[key.first].session])];
        ch.first.push_back(*d.snapshots[key.first].measured_world_from_flange);
        ch.second.push_back(sols[0].first);
      }
    }
    std::string best_object;
    const auto* best = LongestChain(chains, &best_object);
    Pose x;
    if (!best || best->first.size() < 3 || !ClosedFormHandEye(best->first, best->second, &x)) {
      out.notes.push_back("camera/" + cam.name +
                          ": fewer than 3 views of an object, no hand-eye calibration");
      continue;
    }
    camera_pose[CameraFrameName(cam.name)] = x;
    out.frames.frames.push_back({CameraFrameName(cam.name), FrameKind::kHandEye, "flange", x, std::nullopt});
  }
  // 3. and 4. The object poses: coarse from the global cameras, fine from the arm camera.
  std::map<std::string, std::vector<Pose>> coarse, fine;
  for (const auto& [key, img] : images) {
    const Camera& cam = cell.cameras[key.second];
    auto it = camera_pose.find(CameraFrameName(cam.name));
    if (it == camera_pose.end()) continue;
    const Snapshot& snap = d.snapshots[key.first];
    const Pose world_from_camera =
        cam.mount.kind == MountKind::kWorld ? it->second : *snap.measured_world_from_flange * it->second;
    for (const auto& [o, camera_from_object] : object_poses(cam.intrinsics, img)) {
      const std::string name = ObjectFrameName(o, cell.sessions[snap.session]);
      (cam.mount.kind == MountKind::kWorld ? coarse : fine)[name].push_back(world_from_camera *
                                                                            camera_from_object);
    }
  }
  for (const auto& [name, samples] : coarse) {
    out.global_objects[name] = MeanPose(samples);
    out.spread["global:" + name] = Spread(samples, out.global_objects[name]);
  }
  for (const auto& [name, samples] : fine) {
    const Pose mean = MeanPose(samples);
    out.frames.frames.push_back({name, FrameKind::kObject, "world", mean, std::nullopt});
    out.spread[name] = Spread(samples, mean);
  }
  // An object the arm camera never saw keeps its coarse pose.
  for (const auto& [name, pose] : out.global_objects)
    if (!fine.count(name)) {
      out.frames.frames.push_back({name, FrameKind::kObject, "world", pose, std::nullopt});
      out.notes.push_back(name +
                          ": not seen by the arm camera, the coarse pose from the global cameras is given");
    }
  if (coarse.empty() && fine.empty())
    throw std::invalid_argument("no object pose: the baseline needs markers with CAD offsets on an object");
  return out;
}

}  // namespace cellcal
