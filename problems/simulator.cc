// Scenario builders and the observation model of the simulator (see simulator.h). A builder lays out the cell
// and the true poses; Observe() then projects every point of every target into every camera at every
// snapshot, keeps what a real camera would detect, and adds noise and outliers. A fixed camera sees a static
// target once per session (its corner errors would repeat in every further image of the same scene).
#include "problems/simulator.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>

#include "problems/random.h"

namespace cellcal {
namespace {

// Everything a builder decides; Observe() turns it into a dataset.
struct Scene {
  Cell cell;                                         // as declared in cell.yaml (CAD offsets, noise settings)
  std::vector<Pose> mount_from_camera;               // true, per camera
  std::vector<Pose> mount_from_target;               // true, per target
  std::vector<std::vector<Pose>> world_from_object;  // true, [object][session]
  std::vector<std::pair<double, double>> range_m;    // per camera: plausible detection range
  struct Shot {
    int id = 0;
    int session = 0;
    Pose world_from_flange;              // true (robot scenarios)
    std::vector<Pose> world_from_board;  // true, per board
  };
  std::vector<Shot> shots;
  std::vector<double> pixel_noise_px;  // simulated, per camera
};

struct Settings {
  double robot_noise_mm, robot_noise_deg, marker_noise_mm, marker_noise_deg, outliers;
  std::optional<double> pixel_noise_px;
  int snapshots;
};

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
               double sigma_t_m = 0,
               double sigma_r_rad = 0) {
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

// A face of a box: its centre, and a marker frame with z along the outward normal and y up (top: y along +y).
struct Face {
  Eigen::Vector3d centre;
  Eigen::Matrix3d rotation;  // columns: face x, face y, normal
};

Face BoxFace(const Eigen::Vector3d& size, const std::string& which) {
  const double lx = size.x(), ly = size.y(), lz = size.z();
  Face f;
  Eigen::Vector3d n, y = Eigen::Vector3d::UnitZ();
  if (which == "top") {
    f.centre = {0, 0, lz};
    f.rotation.setIdentity();
    return f;
  }
  if (which == "-x") f.centre = {-lx / 2, 0, lz / 2}, n = -Eigen::Vector3d::UnitX();
  if (which == "+x") f.centre = {lx / 2, 0, lz / 2}, n = Eigen::Vector3d::UnitX();
  if (which == "-y") f.centre = {0, -ly / 2, lz / 2}, n = -Eigen::Vector3d::UnitY();
  if (which == "+y") f.centre = {0, ly / 2, lz / 2}, n = Eigen::Vector3d::UnitY();
  f.rotation.col(0) = y.cross(n);
  f.rotation.col(1) = y;
  f.rotation.col(2) = n;
  return f;
}

struct MarkerPlacement {
  std::string face;
  double u, v;  // along face x and y, metres
};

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

// Points of target t seen by a camera with pose world_from_camera, the target at world_from_target. Returns
// (point id, noise-free pixel) of the points a detector would report.
std::vector<std::pair<int, Eigen::Vector2d>> VisiblePoints(const Camera& cam,
                                                           const std::pair<double, double>& range,
                                                           const Pose& world_from_camera,
                                                           const Target& target,
                                                           const Pose& world_from_target) {
  std::vector<std::pair<int, Eigen::Vector2d>> out;
  const Pose camera_from_target = world_from_camera.Inverse() * world_from_target;
  const auto normal = target.geometry.FrontNormal();
  const double cos_max = std::cos(DegToRad(kMaxViewAngleDeg));
  const auto& in = cam.intrinsics;
  std::vector<bool> ok;
  const auto points = target.geometry.Points();
  for (const TargetPoint& p : points) {
    const Eigen::Vector3d pc = camera_from_target * p.position_m;
    bool seen = pc.z() > 0 && pc.norm() >= range.first && pc.norm() <= range.second;
    if (seen && normal) {
      const Eigen::Vector3d n = camera_from_target.rotation * *normal;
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

int CountVisible(const Scene& s,
                 int camera,
                 const Scene::Shot& shot,
                 const std::function<bool(const Target&)>& which) {
  const Camera& c = s.cell.cameras[camera];
  const Pose wc = WorldFromMount(s, c.mount, shot) * s.mount_from_camera[camera];
  int n = 0;
  for (size_t t = 0; t < s.cell.targets.size(); ++t) {
    const Target& tg = s.cell.targets[t];
    if (!which(tg)) continue;
    if (!VisiblePoints(c, s.range_m[camera], wc, tg,
                       WorldFromMount(s, tg.mount, shot) * s.mount_from_target[t])
             .empty())
      ++n;
  }
  return n;
}

// Arm camera snapshots looking at the faces of objects: for each, a face, a point near it, a direction within
// `cone_deg` of the face normal and a distance in [d_min, d_max]; kept when the arm camera sees >=
// min_markers.
void AddArmShots(Scene* s,
                 Rng* rng,
                 int arm_camera,
                 int count,
                 int session,
                 int first_id,
                 const std::vector<std::pair<int, std::vector<std::string>>>& object_faces,
                 const Eigen::Vector3d& size,
                 double d_min,
                 double d_max,
                 double cone_deg,
                 int min_markers) {
  const Pose camera_from_flange = s->mount_from_camera[arm_camera].Inverse();
  for (int k = 0; k < count; ++k) {
    bool found = false;
    for (int attempt = 0; attempt < 2000 && !found; ++attempt) {
      const auto& [obj, faces] = object_faces[(k + attempt) % object_faces.size()];
      const Face f = BoxFace(size, faces[rng->Index(static_cast<int>(faces.size()))]);
      const Pose& wo = s->world_from_object[obj][session];
      const Eigen::Vector3d at_obj = f.centre + rng->Uniform(-0.05, 0.05) * f.rotation.col(0) +
                                     rng->Uniform(-0.04, 0.04) * f.rotation.col(1);
      const Eigen::Vector3d at = wo * at_obj;
      const Eigen::Vector3d dir = RandomInCone(rng, wo.rotation * f.rotation.col(2), DegToRad(cone_deg));
      const Eigen::Vector3d pos = at + rng->Uniform(d_min, d_max) * dir;
      if (pos.z() < wo.translation.z() + 0.05) continue;  // not under the table
      const Pose world_from_camera =
          LookAt(pos, at, Eigen::Vector3d::UnitZ(), DegToRad(rng->Uniform(-60, 60)));
      Scene::Shot shot;
      shot.id = first_id + k;
      shot.session = session;
      shot.world_from_flange = world_from_camera * camera_from_flange;
      shot.world_from_board.assign(s->cell.boards.size(), Pose::Identity());
      const int seen = CountVisible(*s, arm_camera, shot,
                                    [](const Target& t) { return t.mount.kind == MountKind::kObject; });
      if (seen >= min_markers) {
        s->shots.push_back(shot);
        found = true;
      }
    }
    if (!found) throw std::logic_error("simulator: no valid arm camera view found");
  }
}

// The tool target of the paper cell: a 2x2 grid of 100 mm markers on a plate facing back along the flange -z
// (a grid is seen from its -z side, so its axes are the flange's).
void AddToolGrid(Scene* s, int first_id) {
  TargetGeometry g;
  g.kind = TargetKind::kArucoGrid;
  g.dictionary = "DICT_ARUCO_ORIGINAL";
  g.marker_id = first_id;
  g.cols = g.rows = 2;
  g.marker_side_m = 0.10;
  g.separation_m = 0.02;
  // Grid centre (0.11, 0.11) maps to flange (0, 0, -0.04).
  const Pose flange_from_target = Translate(-0.11, -0.11, -0.04);
  AddTarget(
      s, "tool_grid", g, Mount{MountKind::kFlange, ""}, OffsetPrior::kFree, std::nullopt,
      flange_from_target * ExpPose((Vector6d() << 0.01, -0.02, 0.015, 0.002, -0.003, 0.001).finished()));
}

// Hand-eye of the arm camera: about 10 cm from the flange, looking along the flange z.
Pose ArmHandEye() {
  return Translate(0.06, -0.05, 0.06) * RotZ(90) * RotX(4) *
         Pose(Eigen::Quaterniond(Eigen::AngleAxisd(DegToRad(-3), Eigen::Vector3d::UnitY())),
              Eigen::Vector3d::Zero());
}

const Eigen::Vector3d kPaperBox(0.4, 0.3, 0.2);
const std::vector<MarkerPlacement> kPaperLayout = {{"top", -0.1, -0.07}, {"top", 0.1, 0.07},
                                                   {"-x", -0.08, 0.0},   {"-x", 0.08, 0.0},
                                                   {"-y", -0.1, 0.0},    {"-y", 0.1, 0.0}};

// Two global cameras on stands about 1.5 m from the object, placed in the object's frame.
void AddPaperGlobals(Scene* s, const Settings& st, const Pose& world_from_scene_centre, double noise) {
  const Eigen::Vector3d look = world_from_scene_centre * Eigen::Vector3d(0, 0, 0.35);
  const Eigen::Vector3d p0 = world_from_scene_centre * Eigen::Vector3d(-1.0, -0.8, 0.9);
  const Eigen::Vector3d p1 = world_from_scene_centre * Eigen::Vector3d(0.6, -1.2, 0.8);
  AddCamera(s, st, "global_0", MountKind::kWorld, KinectIntrinsics(), noise,
            LookAt(p0, look, Eigen::Vector3d::UnitZ()), 0.5, 3.5);
  AddCamera(s, st, "global_1", MountKind::kWorld, KinectIntrinsics(), noise,
            LookAt(p1, look, Eigen::Vector3d::UnitZ()), 0.5, 3.5);
}

void SetRobot(Scene* s, const Settings& st, LengthUnit unit, RotationConvention rot) {
  s->cell.robot.present = true;
  s->cell.robot.noise_translation_m = st.robot_noise_mm * 1e-3;
  s->cell.robot.noise_rotation_rad = DegToRad(st.robot_noise_deg);
  s->cell.robot.pose_length_unit = unit;
  s->cell.robot.pose_rotation = rot;
}

Scene BuildPaperCell(Rng* rng, const Settings& st) {
  Scene s;
  s.cell.sessions = {"session_0"};
  s.cell.objects = {"box"};
  SetRobot(&s, st, LengthUnit::kMillimetre,
           RotationConvention{RotationType::kQuaternionWxyz, "", EulerFrame::kIntrinsic});
  const Pose world_from_box = Translate(0.85, 0.05, 0.0) * RotZ(12);
  s.world_from_object = {{world_from_box}};
  AddPaperGlobals(&s, st, world_from_box, 1.0);
  const int arm = AddCamera(&s, st, "arm", MountKind::kFlange, ArmIntrinsics(), 0.3, ArmHandEye(), 0.1, 1.2);
  AddObjectMarkers(&s, rng, st, "box", kPaperBox, kPaperLayout, 0, 0.05);
  AddToolGrid(&s, 10);
  AddArmShots(&s, rng, arm, st.snapshots, 0, 0, {{0, {"top", "top", "-x", "-y"}}}, kPaperBox, 0.3, 0.6, 45,
              2);
  return s;
}

Scene BuildMultiObject(Rng* rng, const Settings& st) {
  Scene s;
  s.cell.sessions = {"session_0", "session_1"};
  s.cell.objects = {"box_a", "box_b", "box_c"};
  SetRobot(&s, st, LengthUnit::kMillimetre,
           RotationConvention{RotationType::kQuaternionWxyz, "", EulerFrame::kIntrinsic});
  const Pose a = Translate(0.80, -0.45, 0.0) * RotZ(-15);
  const Pose b0 = Translate(0.85, 0.10, 0.0) * RotZ(5);
  const Pose b1 = Translate(0.95, 0.16, 0.0) * RotZ(25);  // box_b is moved between the sessions
  const Pose c = Translate(0.75, 0.62, 0.0) * RotZ(20);
  s.world_from_object = {{a, a}, {b0, b1}, {c, c}};
  const Pose centre = Translate(0.85, 0.08, 0.0);
  AddPaperGlobals(&s, st, Translate(0.0, -0.3, 0.0) * centre, 1.0);
  s.range_m[0].second = s.range_m[1].second = 4.0;
  const int arm = AddCamera(&s, st, "arm", MountKind::kFlange, ArmIntrinsics(), 0.3, ArmHandEye(), 0.1, 1.2);
  for (int o = 0; o < 3; ++o)
    AddObjectMarkers(&s, rng, st, s.cell.objects[o], kPaperBox, kPaperLayout, 6 * o, 0.05);
  AddToolGrid(&s, 20);
  const std::vector<std::string> faces = {"top", "top", "-x", "-y"};
  for (int session = 0; session < 2; ++session)
    AddArmShots(&s, rng, arm, st.snapshots, session, session * st.snapshots,
                {{0, faces}, {1, faces}, {2, faces}}, kPaperBox, 0.3, 0.6, 45, 2);
  return s;
}

Scene BuildEyeInHand(Rng* rng, const Settings& st) {
  Scene s;
  s.cell.sessions = {"session_0"};
  SetRobot(&s, st, LengthUnit::kMetre,
           RotationConvention{RotationType::kRotationVectorRad, "", EulerFrame::kIntrinsic});
  const int arm = AddCamera(&s, st, "arm", MountKind::kFlange, ArmIntrinsics(), 0.3, ArmHandEye(), 0.1, 1.2);
  TargetGeometry g;
  g.kind = TargetKind::kChessboard;
  g.cols = 9, g.rows = 6, g.square_m = 0.03;
  // Lying on the table, its seen side (-z) up.
  const Pose world_from_board = Translate(0.75, -0.1, 0.0) * RotZ(15) * RotX(180);
  AddTarget(&s, "chessboard", g, Mount{MountKind::kWorld, ""}, OffsetPrior::kFree, std::nullopt,
            world_from_board);
  const Eigen::Vector3d centre = world_from_board * Eigen::Vector3d(0.12, 0.075, 0);
  const Pose camera_from_flange = s.mount_from_camera[arm].Inverse();
  for (int k = 0; k < st.snapshots; ++k) {
    bool found = false;
    for (int attempt = 0; attempt < 2000 && !found; ++attempt) {
      const Eigen::Vector3d at =
          centre + Eigen::Vector3d(rng->Uniform(-0.03, 0.03), rng->Uniform(-0.03, 0.03), 0);
      const Eigen::Vector3d pos =
          at + rng->Uniform(0.35, 0.6) * RandomInCone(rng, Eigen::Vector3d::UnitZ(), DegToRad(40));
      Scene::Shot shot;
      shot.id = k;
      shot.world_from_flange =
          LookAt(pos, at, Eigen::Vector3d::UnitX(), DegToRad(rng->Uniform(-90, 90))) * camera_from_flange;
      if (CountVisible(s, arm, shot, [](const Target&) { return true; }) == 1)
        s.shots.push_back(shot), found = true;
    }
    if (!found) throw std::logic_error("simulator: no valid eye-in-hand view found");
  }
  return s;
}

Scene BuildEyeToHand(Rng* rng, const Settings& st) {
  Scene s;
  s.cell.sessions = {"session_0"};
  SetRobot(&s, st, LengthUnit::kMillimetre,
           RotationConvention{RotationType::kEulerDeg, "ZYX", EulerFrame::kIntrinsic});
  const CameraIntrinsics in = MakeIntrinsics(1280, 1024, 1400, 1400, 640, 512, {-0.1, 0.05, 0, 0, 0});
  const Eigen::Vector3d look(0.7, 0.0, 0.35);
  const int cam = AddCamera(&s, st, "fixed_cam", MountKind::kWorld, in, 0.5,
                            LookAt(Eigen::Vector3d(0.7, 1.0, 0.9), look, Eigen::Vector3d::UnitZ()), 0.3, 2.5);
  TargetGeometry g;
  g.kind = TargetKind::kCharuco;
  g.cols = 7, g.rows = 5, g.square_m = 0.03, g.marker_side_m = 0.022, g.dictionary = "DICT_5X5_100";
  const Eigen::Vector3d board_centre(0.105, 0.075, 0);
  // Seen from its -z side: board z = -flange z, board centre at flange (0, 0, 0.01).
  const Pose flange_from_board = Translate(-0.105, 0.075, 0.01) * RotX(180);
  AddTarget(&s, "charuco", g, Mount{MountKind::kFlange, ""}, OffsetPrior::kFree, std::nullopt,
            flange_from_board);
  const Eigen::Vector3d cam_pos = s.mount_from_camera[cam].translation;
  for (int k = 0; k < st.snapshots; ++k) {
    bool found = false;
    for (int attempt = 0; attempt < 2000 && !found; ++attempt) {
      const Eigen::Vector3d p =
          look + Eigen::Vector3d(rng->Uniform(-0.15, 0.15), rng->Uniform(-0.1, 0.1), rng->Uniform(-0.1, 0.1));
      const Eigen::Vector3d n = RandomInCone(rng, cam_pos - p, DegToRad(35));
      const Pose world_from_board =
          LookAt(p, p - n, Eigen::Vector3d::UnitZ(), DegToRad(rng->Uniform(-90, 90))) *
          Pose(Eigen::Quaterniond::Identity(), -board_centre);
      Scene::Shot shot;
      shot.id = k;
      shot.world_from_flange = world_from_board * flange_from_board.Inverse();
      if (CountVisible(s, cam, shot, [](const Target&) { return true; }) == 1)
        s.shots.push_back(shot), found = true;
    }
    if (!found) throw std::logic_error("simulator: no valid eye-to-hand view found");
  }
  return s;
}

Scene BuildMultiCamera(Rng* rng, const Settings& st) {
  Scene s;
  s.cell.sessions = {"session_0"};
  s.cell.boards = {"wand"};
  const CameraIntrinsics in = MakeIntrinsics(1280, 800, 900, 900, 640, 400, {-0.05, 0.02, 0, 0, 0});
  const Eigen::Vector3d centre(0, 0, 0.9);
  std::vector<Pose> room_from_camera;
  for (int i = 0; i < 4; ++i) {
    const double a = DegToRad(45 + 90 * i + (i == 2 ? 8 : 0));
    const Eigen::Vector3d p(1.8 * std::cos(a), 1.8 * std::sin(a), 1.5 + 0.1 * i);
    room_from_camera.push_back(LookAt(p, centre, Eigen::Vector3d::UnitZ()));
  }
  // world = camera 0.
  const Pose world_from_room = room_from_camera[0].Inverse();
  for (int i = 0; i < 4; ++i)
    AddCamera(&s, st, "cam_" + std::to_string(i), MountKind::kWorld, in, 0.5,
              world_from_room * room_from_camera[i], 0.3, 4.0);
  s.cell.cameras[0].fixed = true;
  s.cell.cameras[0].mount_from_camera = Pose::Identity();
  TargetGeometry g;
  g.kind = TargetKind::kCharuco;
  g.cols = 6, g.rows = 8, g.square_m = 0.04, g.marker_side_m = 0.03, g.dictionary = "DICT_4X4_50";
  AddTarget(&s, "wand_board", g, Mount{MountKind::kBoard, "wand"}, OffsetPrior::kFixed, Pose::Identity(),
            Pose::Identity());
  const Eigen::Vector3d board_centre(0.12, 0.16, 0);
  for (int k = 0; k < st.snapshots; ++k) {
    bool found = false;
    for (int attempt = 0; attempt < 2000 && !found; ++attempt) {
      const Eigen::Vector3d p =
          centre + Eigen::Vector3d(rng->Uniform(-0.4, 0.4), rng->Uniform(-0.4, 0.4), rng->Uniform(-0.3, 0.3));
      const int i = rng->Index(4);
      const Eigen::Vector3d mid = (room_from_camera[i].translation - p).normalized() +
                                  (room_from_camera[(i + 1) % 4].translation - p).normalized();
      const Eigen::Vector3d n = RandomInCone(rng, mid, DegToRad(25));
      const Pose room_from_board =
          LookAt(p, p - n, Eigen::Vector3d::UnitZ(), DegToRad(rng->Uniform(-180, 180))) *
          Pose(Eigen::Quaterniond::Identity(), -board_centre);
      Scene::Shot shot;
      shot.id = k;
      shot.world_from_board = {world_from_room * room_from_board};
      int cams = 0;
      for (int c = 0; c < 4; ++c) cams += CountVisible(s, c, shot, [](const Target&) { return true; });
      if (cams >= 2) s.shots.push_back(shot), found = true;
    }
    if (!found) throw std::logic_error("simulator: no valid multi-camera view found");
  }
  return s;
}

Scene BuildLargeCell(Rng* rng, const Settings& st) {
  Scene s;
  s.cell.sessions = {"session_0"};
  SetRobot(&s, st, LengthUnit::kMillimetre,
           RotationConvention{RotationType::kQuaternionWxyz, "", EulerFrame::kIntrinsic});
  const CameraIntrinsics in = MakeIntrinsics(1280, 1024, 1100, 1100, 640, 512, {-0.08, 0.03, 0, 0, 0});
  for (int i = 0; i < 8; ++i) {
    const double a = DegToRad(22.5 + 45 * i);
    const Eigen::Vector3d p(3.2 * std::cos(a), 3.2 * std::sin(a), 2.6);
    AddCamera(&s, st, "global_" + std::to_string(i), MountKind::kWorld, in, 0.5,
              LookAt(p, Eigen::Vector3d(0, 0, 0.5), Eigen::Vector3d::UnitZ()), 0.5, 6.0);
  }
  const int arm = AddCamera(&s, st, "arm", MountKind::kFlange, ArmIntrinsics(), 0.3, ArmHandEye(), 0.1, 1.2);
  const Eigen::Vector3d size(0.6, 0.4, 0.3);
  std::vector<MarkerPlacement> layout;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 2; ++j) layout.push_back({"top", -0.21 + 0.14 * i, -0.09 + 0.18 * j});
  for (const char* f : {"-x", "-y", "+y"})
    for (int i = 0; i < 4; ++i)
      layout.push_back({f, std::string(f) == "-x" ? -0.135 + 0.09 * i : -0.21 + 0.14 * i, 0.0});
  std::vector<std::pair<int, std::vector<std::string>>> faces;
  for (int o = 0; o < 10; ++o) {
    const std::string name = "object_" + std::to_string(o);
    s.cell.objects.push_back(name);
    const double a = DegToRad(-135 + 30 * o);
    s.world_from_object.push_back({Translate(1.1 * std::cos(a), 1.1 * std::sin(a), 0.0) * RotZ(RadToDeg(a))});
    AddObjectMarkers(&s, rng, st, name, size, layout, 20 * o, 0.06);
    faces.push_back({o, {"top", "top", "-x", "-y", "+y"}});
  }
  // The large tool target: 100 LED-like points on a 0.12 m sphere behind the flange, visible from every side.
  TargetGeometry g;
  g.kind = TargetKind::kPoints;
  for (int i = 0; i < 100; ++i) {
    const double z = 1 - 2 * (i + 0.5) / 100.0, r = std::sqrt(1 - z * z), phi = i * 2.399963229728653;
    g.points.push_back({i, 0.12 * Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z)});
  }
  AddTarget(&s, "tool_sphere", g, Mount{MountKind::kFlange, ""}, OffsetPrior::kFree, std::nullopt,
            Translate(0.0, 0.0, -0.25));
  AddArmShots(&s, rng, arm, st.snapshots, 0, 0, faces, size, 0.3, 0.6, 40, 2);
  return s;
}

struct ScenarioDef {
  std::string name;
  int default_snapshots;
  std::function<Scene(Rng*, const Settings&)> build;
};

const std::vector<ScenarioDef>& Scenarios() {
  static const std::vector<ScenarioDef> defs = {
      {"paper_cell", 30, BuildPaperCell},     {"eye_in_hand", 20, BuildEyeInHand},
      {"eye_to_hand", 20, BuildEyeToHand},    {"multi_camera", 50, BuildMultiCamera},
      {"multi_object", 30, BuildMultiObject}, {"large_cell", 2000, BuildLargeCell},
  };
  return defs;
}

void CheckOverride(const std::optional<double>& v, const char* flag, double lo, double hi) {
  if (v && !(std::isfinite(*v) && *v >= lo && *v <= hi)) {
    std::ostringstream m;
    m << "--" << flag << "=" << *v << ": expected a number in [" << lo << ", " << hi << "]";
    throw std::invalid_argument(m.str());
  }
}

// Projects, filters, adds noise and outliers; fills dataset.observations and truth.outliers.
void Observe(const Scene& s, Rng* rng, double outlier_fraction, Dataset* d, Truth* truth) {
  const Cell& cell = s.cell;
  std::vector<int> first_shot_of_session(cell.sessions.size(), -1);
  for (size_t k = 0; k < s.shots.size(); ++k)
    if (first_shot_of_session[s.shots[k].session] < 0)
      first_shot_of_session[s.shots[k].session] = static_cast<int>(k);
  for (size_t k = 0; k < s.shots.size(); ++k) {
    const Scene::Shot& shot = s.shots[k];
    for (size_t c = 0; c < cell.cameras.size(); ++c) {
      const Camera& cam = cell.cameras[c];
      const Pose world_from_camera = WorldFromMount(s, cam.mount, shot) * s.mount_from_camera[c];
      // Visible targets of this image first, so that a swapped id goes to a marker not in the image.
      std::vector<std::vector<std::pair<int, Eigen::Vector2d>>> seen(cell.targets.size());
      for (size_t t = 0; t < cell.targets.size(); ++t) {
        const Target& tg = cell.targets[t];
        const bool static_scene = cam.mount.kind == MountKind::kWorld && tg.mount.IsStatic();
        if (static_scene && first_shot_of_session[shot.session] != static_cast<int>(k)) continue;
        seen[t] = VisiblePoints(cam, s.range_m[c], world_from_camera, tg,
                                WorldFromMount(s, tg.mount, shot) * s.mount_from_target[t]);
      }
      const double sigma = s.pixel_noise_px[c];
      const int w = cam.intrinsics.width_px, h = cam.intrinsics.height_px;
      // Outliers: a marker seen in this image may be reported under the id of a marker that is not in it
      // (each such id used once per image); every other point may be a wrong pixel. Both together make about
      // `outlier_fraction` of the points.
      std::vector<bool> label_used(cell.targets.size(), false);
      for (size_t t = 0; t < cell.targets.size(); ++t) label_used[t] = !seen[t].empty();
      for (size_t t = 0; t < cell.targets.size(); ++t) {
        if (seen[t].empty()) continue;
        int label = static_cast<int>(t);
        std::vector<int> candidates;
        if (outlier_fraction > 0 && cell.targets[t].geometry.kind == TargetKind::kMarker)
          for (size_t u = 0; u < cell.targets.size(); ++u)
            if (!label_used[u] && cell.targets[u].geometry.kind == TargetKind::kMarker &&
                cell.targets[u].geometry.dictionary == cell.targets[t].geometry.dictionary)
              candidates.push_back(static_cast<int>(u));
        double pixel_fraction = outlier_fraction;
        if (!candidates.empty()) {
          pixel_fraction = (outlier_fraction / 2) / (1 - outlier_fraction / 2);
          if (rng->Uniform() < outlier_fraction / 2) {
            label = candidates[rng->Index(static_cast<int>(candidates.size()))];
            label_used[label] = true;
          }
        }
        for (const auto& [id, uv_true] : seen[t]) {
          Eigen::Vector2d uv = uv_true + Eigen::Vector2d(rng->Normal(), rng->Normal()) * sigma;
          std::string outlier_kind = label != static_cast<int>(t) ? "swapped_id" : "";
          if (outlier_kind.empty() && pixel_fraction > 0 && rng->Uniform() < pixel_fraction) {
            for (int attempt = 0; attempt < 20 && outlier_kind.empty(); ++attempt) {
              const double r = rng->Uniform(10, 50), a = rng->Uniform(0, 2 * kPi);
              const Eigen::Vector2d moved = uv + r * Eigen::Vector2d(std::cos(a), std::sin(a));
              if (moved.x() > 0 && moved.x() < w - 1 && moved.y() > 0 && moved.y() < h - 1)
                uv = moved, outlier_kind = "wrong_pixel";
            }
          }
          // Pixels are written with 6 decimals; keep exactly what a reader will get back.
          uv.x() = std::round(uv.x() * 1e6) / 1e6;
          uv.y() = std::round(uv.y() * 1e6) / 1e6;
          if (!(uv.x() >= -0.5 && uv.x() <= w - 0.5 && uv.y() >= -0.5 && uv.y() <= h - 0.5)) continue;
          Observation o;
          o.snapshot = static_cast<int>(k);
          o.camera = static_cast<int>(c);
          o.target = label;
          o.point = id;
          o.u_px = uv.x();
          o.v_px = uv.y();
          d->observations.push_back(o);
          if (!outlier_kind.empty())
            truth->outliers.push_back({shot.id, cam.name, cell.targets[label].name, id, outlier_kind});
        }
      }
    }
  }
}

std::string Num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

}  // namespace

const std::vector<std::string>& ScenarioNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& d : Scenarios()) v.push_back(d.name);
    return v;
  }();
  return names;
}

Simulation Simulate(const std::string& scenario, uint64_t seed, const SimulationOverrides& ov) {
  const ScenarioDef* def = nullptr;
  for (const auto& d : Scenarios())
    if (d.name == scenario) def = &d;
  if (!def) {
    std::string names;
    for (const auto& n : ScenarioNames()) names += (names.empty() ? "" : ", ") + n;
    throw std::invalid_argument("--scenario=" + scenario + ": unknown scenario (expected one of " + names +
                                ")");
  }
  CheckOverride(ov.pixel_noise_px, "pixel_noise", 0, 100);
  CheckOverride(ov.robot_noise_mm, "robot_noise_mm", 0, 100);
  CheckOverride(ov.robot_noise_deg, "robot_noise_deg", 0, 10);
  CheckOverride(ov.marker_noise_mm, "marker_noise_mm", 0, 100);
  CheckOverride(ov.marker_noise_deg, "marker_noise_deg", 0, 10);
  CheckOverride(ov.outliers, "outliers", 0, 0.5);
  if (ov.snapshots && (*ov.snapshots < 1 || *ov.snapshots > 100000))
    throw std::invalid_argument("--snapshots=" + std::to_string(*ov.snapshots) +
                                ": expected an integer in [1, 100000]");

  Settings st;
  st.pixel_noise_px = ov.pixel_noise_px;
  st.robot_noise_mm = ov.robot_noise_mm.value_or(0.1);
  st.robot_noise_deg = ov.robot_noise_deg.value_or(0.01);
  st.marker_noise_mm = ov.marker_noise_mm.value_or(0.5);
  st.marker_noise_deg = ov.marker_noise_deg.value_or(0.3);
  st.outliers = ov.outliers.value_or(0.0);
  st.snapshots = ov.snapshots.value_or(def->default_snapshots);

  Rng rng(seed);
  Scene s = def->build(&rng, st);
  Simulation sim;
  Dataset& d = sim.dataset;
  Truth& truth = sim.truth;
  d.cell = s.cell;
  // Robot measurements: the truth perturbed by the repeatability, in the flange frame.
  Rng robot_rng(seed * 0x9e3779b97f4a7c15ULL + 17);
  for (const Scene::Shot& shot : s.shots) {
    Snapshot snap;
    snap.id = shot.id;
    snap.session = shot.session;
    if (s.cell.robot.present) {
      Vector6d e;
      e.head<3>() = robot_rng.Normal3(DegToRad(st.robot_noise_deg));
      e.tail<3>() = robot_rng.Normal3(st.robot_noise_mm * 1e-3);
      snap.measured_world_from_flange = shot.world_from_flange * ExpPose(e);
    }
    d.snapshots.push_back(snap);
  }
  Observe(s, &rng, st.outliers, &d, &truth);

  // Truth frames.
  for (size_t c = 0; c < s.cell.cameras.size(); ++c) {
    const Camera& cam = s.cell.cameras[c];
    truth.frames.frames.push_back(
        {CameraFrameName(cam.name),
         cam.mount.kind == MountKind::kFlange ? FrameKind::kHandEye : FrameKind::kCamera,
         cam.mount.ToString(), s.mount_from_camera[c]});
    truth.pixel_noise_px[cam.name] = s.pixel_noise_px[c];
  }
  for (size_t t = 0; t < s.cell.targets.size(); ++t)
    truth.frames.frames.push_back({TargetFrameName(s.cell.targets[t].name), FrameKind::kTarget,
                                   s.cell.targets[t].mount.ToString(), s.mount_from_target[t]});
  for (size_t o = 0; o < s.cell.objects.size(); ++o)
    for (size_t k = 0; k < s.cell.sessions.size(); ++k)
      truth.frames.frames.push_back({ObjectFrameName(s.cell.objects[o], s.cell.sessions[k]),
                                     FrameKind::kObject, "world", s.world_from_object[o][k]});
  for (const Scene::Shot& shot : s.shots) {
    if (s.cell.robot.present)
      truth.frames.frames.push_back(
          {FlangeFrameName(shot.id), FrameKind::kFlange, "world", shot.world_from_flange});
    for (size_t b = 0; b < s.cell.boards.size(); ++b)
      truth.frames.frames.push_back(
          {BoardFrameName(s.cell.boards[b], shot.id), FrameKind::kBoard, "world", shot.world_from_board[b]});
  }
  truth.provenance["scenario"] = scenario;
  truth.provenance["seed"] = std::to_string(seed);
  truth.provenance["snapshots"] = std::to_string(st.snapshots);
  truth.provenance["robot_noise_mm"] = Num(st.robot_noise_mm);
  truth.provenance["robot_noise_deg"] = Num(st.robot_noise_deg);
  truth.provenance["marker_noise_mm"] = Num(st.marker_noise_mm);
  truth.provenance["marker_noise_deg"] = Num(st.marker_noise_deg);
  truth.provenance["outliers"] = Num(st.outliers);
  return sim;
}

}  // namespace cellcal
