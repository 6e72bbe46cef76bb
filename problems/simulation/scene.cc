// The simulator's scene helpers (see scene.h): camera and target set-up with their truth, box faces, random
// directions, the visibility rules, and where a moving board is when a camera exposes it.
#include "problems/simulation/scene.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>

#include "problems/simulation/simulator.h"

namespace cellcal::simulation {

CameraIntrinsics MakeIntrinsics(
    int w, int h, double fx, double fy, double cx, double cy, std::vector<double> d) {
  CameraIntrinsics in;
  in.width_px = w, in.height_px = h, in.fx_px = fx, in.fy_px = fy, in.cx_px = cx, in.cy_px = cy;
  in.distortion = std::move(d);
  return in;
}

// Kinect-class global camera (Schmidt & Wang 2013).
CameraIntrinsics KinectIntrinsics() {
  return MakeIntrinsics(640, 480, 525.0, 525.0, 319.5, 239.5, {0.02, -0.06, 0, 0, 0});
}
// The arm camera of the second source report.
CameraIntrinsics ArmIntrinsics() {
  return MakeIntrinsics(640, 480, 595.4996, 596.40136, 310.64632, 236.42889,
                        {-0.419815, 0.170359, 0.002695, 0.000189, 0});
}

Pose RotZ(double deg) {
  return Pose(Eigen::Quaterniond(Eigen::AngleAxisd(DegToRad(deg), Eigen::Vector3d::UnitZ())),
              Eigen::Vector3d::Zero());
}
Pose RotX(double deg) {
  return Pose(Eigen::Quaterniond(Eigen::AngleAxisd(DegToRad(deg), Eigen::Vector3d::UnitX())),
              Eigen::Vector3d::Zero());
}
Pose Translate(double x, double y, double z) {
  return Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(x, y, z));
}

// `nominal_noise_px` is the scenario's noise for this camera; --pixel_noise overrides it. The declared noise
// (the whitening scale) stays nominal for noise-free data: any positive value gives the same solution there.
int AddCamera(Scene* s,
              const Settings& st,
              const std::string& name,
              MountKind mount,
              const CameraIntrinsics& in,
              double nominal_noise_px,
              const Pose& mount_from_camera,
              double min_range_m,
              double max_range_m) {
  const double simulated = st.pixel_noise_px.value_or(nominal_noise_px);
  Camera c;
  c.name = name;
  c.mount = Mount{mount, ""};
  c.intrinsics = in;
  c.pixel_noise_px = simulated > 0 ? simulated : nominal_noise_px;
  s->cell.cameras.push_back(c);
  s->mount_from_camera.push_back(mount_from_camera);
  s->range_m.emplace_back(min_range_m, max_range_m);
  s->pixel_noise_px.push_back(simulated);
  return static_cast<int>(s->cell.cameras.size()) - 1;
}

// Adds a target; `cad` is the nominal offset, `truth` the true one.
void AddTarget(Scene* s,
               const std::string& name,
               const TargetGeometry& g,
               const Mount& mount,
               OffsetPrior prior,
               const std::optional<Pose>& cad,
               const Pose& truth,
               double sigma_t_m,
               double sigma_r_rad) {
  Target t;
  t.name = name;
  t.geometry = g;
  t.mount = mount;
  t.prior = prior;
  t.mount_from_target = cad;
  t.prior_sigma_translation_m = sigma_t_m;
  t.prior_sigma_rotation_rad = sigma_r_rad;
  s->cell.targets.push_back(t);
  s->mount_from_target.push_back(truth);
}

TargetGeometry Marker(const std::string& dict, int id, double side_m) {
  TargetGeometry g;
  g.kind = TargetKind::kMarker;
  g.dictionary = dict;
  g.marker_id = id;
  g.marker_side_m = side_m;
  return g;
}

Face BoxFace(const Eigen::Vector3d& size, const std::string& which) {
  const double lx = size.x(), ly = size.y(), lz = size.z();
  Face f;
  Eigen::Vector3d n = Eigen::Vector3d::Zero(), y = Eigen::Vector3d::UnitZ();
  if (which == "top") {
    f.centre = {0, 0, lz};
    f.rotation.setIdentity();
    return f;
  }
  if (which == "-x") f.centre = {-lx / 2, 0, lz / 2}, n = -Eigen::Vector3d::UnitX();
  if (which == "+x") f.centre = {lx / 2, 0, lz / 2}, n = Eigen::Vector3d::UnitX();
  if (which == "-y") f.centre = {0, -ly / 2, lz / 2}, n = -Eigen::Vector3d::UnitY();
  if (which == "+y") f.centre = {0, ly / 2, lz / 2}, n = Eigen::Vector3d::UnitY();
  CHECK(n.norm() > 0) << "unknown box face " << which;
  f.rotation.col(0) = y.cross(n);
  f.rotation.col(1) = y;
  f.rotation.col(2) = n;
  return f;
}

// Adds the markers of an object with CAD offsets and true offsets perturbed by the placement noise.
void AddObjectMarkers(Scene* s,
                      Rng* rng,
                      const Settings& st,
                      const std::string& object,
                      const Eigen::Vector3d& size,
                      const std::vector<MarkerPlacement>& layout,
                      int first_id,
                      double side_m) {
  const double sig_t = st.marker_noise_mm * 1e-3, sig_r = DegToRad(st.marker_noise_deg);
  const OffsetPrior prior = (sig_t > 0 || sig_r > 0) ? OffsetPrior::kPrior : OffsetPrior::kFixed;
  for (size_t i = 0; i < layout.size(); ++i) {
    const Face f = BoxFace(size, layout[i].face);
    const Pose cad(f.rotation, f.centre + layout[i].u * f.rotation.col(0) + layout[i].v * f.rotation.col(1));
    Vector6d noise;
    noise.head<3>() = rng->Normal3(sig_r);
    noise.tail<3>() = rng->Normal3(sig_t);
    const int id = first_id + static_cast<int>(i);
    AddTarget(s, object + "_m" + std::to_string(id), Marker("DICT_ARUCO_ORIGINAL", id, side_m),
              Mount{MountKind::kObject, object}, prior, cad, cad * ExpPose(noise), sig_t, sig_r);
  }
}

// Unit vector within `max_angle_rad` of `axis`, uniform on the spherical cap.
Eigen::Vector3d RandomInCone(Rng* rng, const Eigen::Vector3d& axis, double max_angle_rad) {
  const double cos_t = rng->Uniform(std::cos(max_angle_rad), 1.0);
  const double sin_t = std::sqrt(std::max(0.0, 1 - cos_t * cos_t));
  const double phi = rng->Uniform(0, 2 * kPi);
  const Eigen::Vector3d a = axis.normalized();
  Eigen::Vector3d b = a.unitOrthogonal();
  const Eigen::Vector3d c = a.cross(b);
  return (cos_t * a + sin_t * (std::cos(phi) * b + std::sin(phi) * c)).normalized();
}

namespace {

// Rolling shutter: the target's pose in the camera when the row where point p appears is exposed, by
// fixed-point iteration from its pose at row 0 (start). Each step shrinks the row's error by pixel speed
// times line time (about 1e-2), so a few steps reach 1e-6 px.
Pose AtOwnRow(const CameraIntrinsics& in,
              const Pose& camera_from_world,
              const PoseAtRow& world_from_target_at_row,
              const Eigen::Vector3d& p,
              const Pose& start) {
  Pose camera_from_target = start;
  double row = 0;
  for (int step = 0; step < 10; ++step) {
    Eigen::Vector2d uv;
    if (!Project(in, camera_from_target * p, &uv)) break;  // behind the camera: not seen at any row
    const bool settled = std::abs(uv.y() - row) < 1e-6;
    row = uv.y();
    camera_from_target = camera_from_world * world_from_target_at_row(row);
    if (settled) break;
  }
  return camera_from_target;
}

}  // namespace

// Points of target t seen by a camera with pose world_from_camera, the target at world_from_target (with
// `rolling`: at row 0). Returns (point id, noise-free pixel) of the points a detector would report.
std::vector<std::pair<int, Eigen::Vector2d>> VisiblePoints(const Camera& cam,
                                                           const std::pair<double, double>& range,
                                                           const Pose& world_from_camera,
                                                           const Target& target,
                                                           const Pose& world_from_target,
                                                           const PoseAtRow& rolling) {
  std::vector<std::pair<int, Eigen::Vector2d>> out;
  const Pose camera_from_target = world_from_camera.Inverse() * world_from_target;
  const auto normal = target.geometry.FrontNormal();
  const double cos_max = std::cos(DegToRad(kMaxViewAngleDeg));
  const auto& in = cam.intrinsics;
  std::vector<bool> ok;
  const auto points = target.geometry.Points();
  Pose at_row;
  for (const TargetPoint& p : points) {
    if (rolling)
      at_row = AtOwnRow(in, world_from_camera.Inverse(), rolling, p.position_m, camera_from_target);
    const Pose& pose = rolling ? at_row : camera_from_target;
    const Eigen::Vector3d pc = pose * p.position_m;
    bool seen = pc.z() > 0 && pc.norm() >= range.first && pc.norm() <= range.second;
    if (seen && normal) {
      const Eigen::Vector3d n = pose.rotation * *normal;
      seen = n.dot(-pc.normalized()) > cos_max;
    }
    Eigen::Vector2d uv;
    if (seen) seen = Project(in, pc, &uv);
    // A strongly distorted lens folds points from far outside the view back in: check the undistorted ray
    // too.
    if (seen) {
      const double xn = pc.x() / pc.z() * in.fx_px + in.cx_px, yn = pc.y() / pc.z() * in.fy_px + in.cy_px;
      seen = xn > -in.width_px && xn < 2.0 * in.width_px && yn > -in.height_px && yn < 2.0 * in.height_px;
    }
    if (seen)
      seen = uv.x() >= kImageMarginPx && uv.x() <= in.width_px - 1 - kImageMarginPx &&
             uv.y() >= kImageMarginPx && uv.y() <= in.height_px - 1 - kImageMarginPx;
    ok.push_back(seen);
    if (seen) out.emplace_back(p.id, uv);
  }
  const TargetKind kind = target.geometry.kind;
  if (target.geometry.DetectedWhole()) {
    if (out.size() != points.size()) out.clear();
  } else if (kind == TargetKind::kArucoGrid) {
    // Each marker of the grid is detected whole or not at all.
    std::vector<std::pair<int, Eigen::Vector2d>> kept;
    for (size_t m = 0; m * 4 < points.size(); ++m)
      if (ok[4 * m] && ok[4 * m + 1] && ok[4 * m + 2] && ok[4 * m + 3])
        for (const auto& e : out)
          if (e.first / 4 == static_cast<int>(m)) kept.push_back(e);
    out.swap(kept);
  } else if (kind == TargetKind::kCharuco) {
    if (out.size() < 6) out.clear();  // too few corners to interpolate a board pose
  }
  return out;
}

Pose WorldFromMount(const Scene& s, const Mount& m, const Scene::Shot& shot) {
  switch (m.kind) {
    case MountKind::kWorld:
      return Pose::Identity();
    case MountKind::kFlange:
      return shot.world_from_flange;
    case MountKind::kObject: {
      const auto& objs = s.cell.objects;
      const int i = static_cast<int>(std::find(objs.begin(), objs.end(), m.name) - objs.begin());
      return s.world_from_object[i][shot.session];
    }
    case MountKind::kBoard: {
      const auto& b = s.cell.boards;
      return shot.world_from_board[std::find(b.begin(), b.end(), m.name) - b.begin()];
    }
  }
  return Pose::Identity();
}

std::vector<std::pair<int, Eigen::Vector2d>> SeenPoints(const Scene& s,
                                                        int camera,
                                                        const Scene::Shot& shot,
                                                        int target) {
  const Camera* declared = &s.cell.cameras[camera];
  Camera with_true_lens;
  if (const auto lens = s.true_lens.find(camera); lens != s.true_lens.end()) {
    with_true_lens = *declared;
    with_true_lens.intrinsics = lens->second;
    declared = &with_true_lens;
  }
  const Camera& c = *declared;
  const Target& tg = s.cell.targets[target];
  const Pose wc = WorldFromMount(s, c.mount, shot) * s.mount_from_camera[camera];
  const Pose& mount_from_target = s.mount_from_target[target];
  if (!s.world_from_board_at || tg.mount.kind != MountKind::kBoard)
    return VisiblePoints(c, s.range_m[camera], wc, tg, WorldFromMount(s, tg.mount, shot) * mount_from_target);
  // A moving board: where it is on this camera's clock (and, with a rolling shutter, at each point's row).
  const double start_s = shot.time_s + (s.clock_offset_s.empty() ? 0.0 : s.clock_offset_s[camera]);
  const auto world_from_target_at = [&](double t_s) {
    Scene::Shot at = shot;
    at.world_from_board = s.world_from_board_at(t_s);
    return WorldFromMount(s, tg.mount, at) * mount_from_target;
  };
  PoseAtRow rolling;
  if (s.line_time_s > 0)
    rolling = [&](double row_px) { return world_from_target_at(start_s + row_px * s.line_time_s); };
  return VisiblePoints(c, s.range_m[camera], wc, tg, world_from_target_at(start_s), rolling);
}

int CountVisible(const Scene& s,
                 int camera,
                 const Scene::Shot& shot,
                 const std::function<bool(const Target&)>& which) {
  int n = 0;
  for (size_t t = 0; t < s.cell.targets.size(); ++t)
    if (which(s.cell.targets[t]) && !SeenPoints(s, camera, shot, static_cast<int>(t)).empty()) ++n;
  return n;
}

}  // namespace cellcal::simulation
