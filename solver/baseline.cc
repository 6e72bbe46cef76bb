// Implementation of the averaging baseline (see baseline.h).
#include "solver/baseline.h"

#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "problems/errors.h"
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

// Pairs of (base_from_gripper, camera_from_target) for one calibration chain.
using Chain = std::pair<std::vector<Pose>, std::vector<Pose>>;

// The chain with the most snapshots (the first of equals), and its key.
template <typename Key>
const Chain* LongestChain(const std::map<Key, Chain>& chains, Key* key) {
  const Chain* best = nullptr;
  for (const auto& [k, ch] : chains)
    if (!best || ch.first.size() > best->first.size()) best = &ch, *key = k;
  return best;
}

struct PointsAndPixels {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> pixels;
};

PointsAndPixels ViewPoints(const CellProblem& cp, const TargetView& v) {
  PointsAndPixels out;
  for (int i = v.first; i < v.end; ++i) {
    out.points.push_back(cp.PointInTarget(i));
    out.pixels.emplace_back(cp.observations()[i].u_px, cp.observations()[i].v_px);
  }
  return out;
}

bool IsObjectMarker(const Cell& cell, int t) {
  return cell.targets[t].mount.kind == MountKind::kObject && cell.targets[t].mount_from_target.has_value();
}

const Pose& WorldFromFlange(const CellProblem& cp, int snapshot) {
  return *cp.dataset().snapshots[snapshot].measured_world_from_flange;
}

// All markers of each object seen in one image, their corners in the object frame through the CAD offsets.
std::map<int, PointsAndPixels> ByObject(const CellProblem& cp, const Image& image) {
  const Cell& cell = cp.cell();
  std::map<int, PointsAndPixels> by_object;
  for (int v = image.first_view; v < image.end_view; ++v) {
    const TargetView& view = cp.views()[v];
    if (!IsObjectMarker(cell, view.target)) continue;
    const Target& t = cell.targets[view.target];
    PointsAndPixels& e = by_object[cp.MountIndex(t.mount)];
    const PointsAndPixels own = ViewPoints(cp, view);
    for (size_t i = 0; i < own.points.size(); ++i)
      e.points.push_back(*t.mount_from_target * own.points[i]), e.pixels.push_back(own.pixels[i]);
  }
  return by_object;
}

// camera_from_object measurements of one image (object index -> camera_from_object): per marker, or one PnP
// over all markers of each object.
std::vector<std::pair<int, Pose>> ObjectPoses(const CellProblem& cp,
                                              const BaselineOptions& opt,
                                              const CameraIntrinsics& in,
                                              const Image& image) {
  const Cell& cell = cp.cell();
  std::vector<std::pair<int, Pose>> poses;
  if (opt.method == BaselineOptions::Method::kPerMarker) {
    for (int v = image.first_view; v < image.end_view; ++v) {
      const TargetView& view = cp.views()[v];
      if (!IsObjectMarker(cell, view.target)) continue;
      const PointsAndPixels pts = ViewPoints(cp, view);
      const auto sols = SolvePnp(in, pts.points, pts.pixels);
      if (sols.empty()) continue;
      const Target& t = cell.targets[view.target];
      poses.emplace_back(cp.MountIndex(t.mount), sols[0].first * t.mount_from_target->Inverse());
    }
  } else {
    for (const auto& [o, pts] : ByObject(cp, image)) {
      const auto sols = SolvePnp(in, pts.points, pts.pixels);
      if (!sols.empty()) poses.emplace_back(o, sols[0].first);
    }
  }
  return poses;
}

// A global camera, eye-to-hand on the tool target (a free target on the flange), with the tool target's
// offset averaged into `out`; none (and a note) with fewer than 3 views of it.
std::optional<Pose> CalibrateGlobalCamera(const CellProblem& cp, int c, BaselineResult* out) {
  const Cell& cell = cp.cell();
  const Camera& cam = cell.cameras[c];
  const FrameInfo& frame = cp.frame(cp.CameraFrame(c));
  std::map<int, Chain> chains;  // tool target -> (flange_from_world, camera_from_tool)
  for (const TargetView& view : cp.views()) {
    const Image& image = cp.images()[view.image];
    if (image.camera != c || cell.targets[view.target].mount.kind != MountKind::kFlange) continue;
    const PointsAndPixels pts = ViewPoints(cp, view);
    const auto sols = SolvePnp(cam.intrinsics, pts.points, pts.pixels);
    if (sols.empty()) continue;
    chains[view.target].first.push_back(WorldFromFlange(cp, image.snapshot).Inverse());
    chains[view.target].second.push_back(sols[0].first);
  }
  int best_t = -1;
  const Chain* best = LongestChain(chains, &best_t);
  Pose x;
  if (!best || best->first.size() < 3 || !ClosedFormHandEye(best->first, best->second, &x)) {
    out->notes.push_back(frame.name + ": fewer than 3 views of the tool target, no eye-to-hand calibration");
    return std::nullopt;
  }
  out->frames.frames.push_back({frame.name, FrameKind::kCamera, "world", x, std::nullopt});
  // The tool target's offset, averaged: flange_from_world * world_from_camera * camera_from_tool.
  const std::string tf = TargetFrameName(cell.targets[best_t].name);
  if (!out->frames.Find(tf)) {
    std::vector<Pose> samples;
    for (size_t i = 0; i < best->first.size(); ++i) samples.push_back(best->first[i] * x * best->second[i]);
    const Pose mean = MeanPose(samples);
    out->frames.frames.push_back({tf, FrameKind::kTarget, "flange", mean, std::nullopt});
    out->spread[tf] = Spread(samples, mean);
  }
  return x;
}

// An arm camera, hand-eye by calibrateHandEye on the object (per image PnP of its markers) of the session
// with the most views; none (and a note) with fewer than 3.
std::optional<Pose> CalibrateArmCamera(const CellProblem& cp, int c, BaselineResult* out) {
  const Camera& cam = cp.cell().cameras[c];
  std::map<std::pair<int, int>, Chain>
      chains;  // (object, session) -> (world_from_flange, camera_from_object)
  for (const Image& image : cp.images()) {
    if (image.camera != c) continue;
    for (const auto& [o, pts] : ByObject(cp, image)) {
      const auto sols = SolvePnp(cam.intrinsics, pts.points, pts.pixels);
      if (sols.empty()) continue;
      Chain& ch = chains[{o, cp.dataset().snapshots[image.snapshot].session}];
      ch.first.push_back(WorldFromFlange(cp, image.snapshot));
      ch.second.push_back(sols[0].first);
    }
  }
  std::pair<int, int> best_object;
  const Chain* best = LongestChain(chains, &best_object);
  Pose x;
  const std::string name = cp.frame(cp.CameraFrame(c)).name;
  if (!best || best->first.size() < 3 || !ClosedFormHandEye(best->first, best->second, &x)) {
    out->notes.push_back(name + ": fewer than 3 views of an object, no hand-eye calibration");
    return std::nullopt;
  }
  out->frames.frames.push_back({name, FrameKind::kHandEye, "flange", x, std::nullopt});
  return x;
}

// Every image's object poses in world, by object frame name: coarse from the global cameras, fine from the
// arm camera; the robot's reported flange poses and the cameras found composed along each camera's mount
// chain.
void ObjectSamples(const CellProblem& cp,
                   const BaselineOptions& opt,
                   const std::vector<std::optional<Pose>>& camera_pose,
                   std::map<std::string, std::vector<Pose>>* coarse,
                   std::map<std::string, std::vector<Pose>>* fine) {
  const Cell& cell = cp.cell();
  std::vector<Pose> poses = cp.GivenPoses();
  for (int c = 0; c < cp.num_cameras(); ++c)
    if (camera_pose[c]) poses[cp.CameraFrame(c).index()] = *camera_pose[c];
  for (const Image& image : cp.images()) {
    const Camera& cam = cell.cameras[image.camera];
    if (!camera_pose[image.camera]) continue;
    const Pose world_from_camera = WorldFrom(cp.CameraChain(image.camera, image.snapshot), poses);
    const int session = cp.dataset().snapshots[image.snapshot].session;
    for (const auto& [o, camera_from_object] : ObjectPoses(cp, opt, cam.intrinsics, image)) {
      const std::string name = ObjectFrameName(cell.objects[o], cell.sessions[session]);
      (cam.mount.kind == MountKind::kWorld ? *coarse : *fine)[name].push_back(world_from_camera *
                                                                              camera_from_object);
    }
  }
}

// 3. and 4. The object poses averaged: coarse from the global cameras, fine from the arm camera.
void AverageObjects(const CellProblem& cp,
                    const BaselineOptions& opt,
                    const std::vector<std::optional<Pose>>& camera_pose,
                    BaselineResult* out) {
  std::map<std::string, std::vector<Pose>> coarse, fine;
  ObjectSamples(cp, opt, camera_pose, &coarse, &fine);
  for (const auto& [name, samples] : coarse) {
    out->global_objects[name] = MeanPose(samples);
    out->spread["global:" + name] = Spread(samples, out->global_objects[name]);
  }
  for (const auto& [name, samples] : fine) {
    const Pose mean = MeanPose(samples);
    out->frames.frames.push_back({name, FrameKind::kObject, "world", mean, std::nullopt});
    out->spread[name] = Spread(samples, mean);
  }
  // An object the arm camera never saw keeps its coarse pose.
  for (const auto& [name, pose] : out->global_objects)
    if (!fine.count(name)) {
      out->frames.frames.push_back({name, FrameKind::kObject, "world", pose, std::nullopt});
      out->notes.push_back(name +
                           ": not seen by the arm camera, the coarse pose from the global cameras is given");
    }
  if (coarse.empty() && fine.empty())
    throw UnsolvableError({"no object pose: the baseline needs markers with CAD offsets on an object"});
}

}  // namespace

BaselineResult RunBaseline(const CellProblem& cp, const BaselineOptions& opt) {
  const Cell& cell = cp.cell();
  if (!cell.robot.present)
    throw UnsolvableError({"the averaging baseline needs robot poses (the paper's cell has a robot)"});
  BaselineResult out;
  std::vector<std::optional<Pose>> camera_pose(cell.cameras.size());  // mount_from_camera
  // 1. Global cameras: eye-to-hand on the tool target.
  for (int c = 0; c < cp.num_cameras(); ++c) {
    const Camera& cam = cell.cameras[c];
    if (cam.mount.kind != MountKind::kWorld) continue;
    if (cam.fixed)
      camera_pose[c] = *cam.mount_from_camera;
    else
      camera_pose[c] = CalibrateGlobalCamera(cp, c, &out);
  }
  // 2. Arm cameras: hand-eye on the object, per session.
  for (int c = 0; c < cp.num_cameras(); ++c)
    if (cell.cameras[c].mount.kind == MountKind::kFlange) camera_pose[c] = CalibrateArmCamera(cp, c, &out);
  AverageObjects(cp, opt, camera_pose, &out);
  return out;
}

}  // namespace cellcal
