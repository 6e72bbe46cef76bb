// The scenarios of the simulator (see simulator.h): paper_cell, eye_in_hand, eye_in_hand_planar, eye_to_hand,
// multi_camera, multi_camera_focal, multi_camera_rational, multi_camera_unsync, multi_camera_rolling,
// multi_object and large_cell, each a builder that lays out the cell and the true poses of its frames (for
// the moving wand, its trajectory and the cameras' timing errors; for a wrong declared lens, the true one).
#include <glog/logging.h>

#include <cmath>
#include <functional>
#include <optional>
#include <stdexcept>

#include "problems/kinematic_identifiability.h"
#include "problems/kinematics.h"
#include "problems/simulation/scene.h"

namespace cellcal::simulation {
namespace {

// Adds `count` shots: for shot k, the first of up to 2000 candidates (candidate(k, attempt)) that is
// acceptable.
void AddShots(Scene* s,
              int count,
              const char* what,
              const std::function<std::optional<Scene::Shot>(int k, int attempt)>& candidate) {
  for (int k = 0; k < count; ++k) {
    bool found = false;
    for (int attempt = 0; attempt < 2000 && !found; ++attempt)
      if (auto shot = candidate(k, attempt)) s->shots.push_back(*shot), found = true;
    if (!found) LOG(FATAL) << "simulator: no valid " << what << " view found";
  }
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
  AddShots(s, count, "arm camera", [&](int k, int attempt) -> std::optional<Scene::Shot> {
    const auto& [obj, faces] = object_faces[(k + attempt) % object_faces.size()];
    const Face f = BoxFace(size, faces[rng->Index(static_cast<int>(faces.size()))]);
    const Pose& wo = s->world_from_object[obj][session];
    // One draw per statement: the order of draws is the dataset (these orders keep the datasets GCC made).
    const double dv = rng->Uniform(-0.04, 0.04), du = rng->Uniform(-0.05, 0.05);
    const Eigen::Vector3d at_obj = f.centre + du * f.rotation.col(0) + dv * f.rotation.col(1);
    const Eigen::Vector3d at = wo * at_obj;
    const Eigen::Vector3d dir = RandomInCone(rng, wo.rotation * f.rotation.col(2), DegToRad(cone_deg));
    const Eigen::Vector3d pos = at + rng->Uniform(d_min, d_max) * dir;
    if (pos.z() < wo.translation.z() + 0.05) return std::nullopt;  // not under the table
    const Pose world_from_camera = LookAt(pos, at, Eigen::Vector3d::UnitZ(), DegToRad(rng->Uniform(-60, 60)));
    Scene::Shot shot;
    shot.id = first_id + k;
    shot.session = session;
    shot.world_from_flange = world_from_camera * camera_from_flange;
    shot.world_from_board.assign(s->cell.boards.size(), Pose::Identity());
    const int seen = CountVisible(*s, arm_camera, shot,
                                  [](const Target& t) { return t.mount.kind == MountKind::kObject; });
    if (seen >= min_markers) return shot;
    return std::nullopt;
  });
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

// The eye-in-hand cell without its snapshots: the arm camera (its index `arm`) and a 9x6 chessboard lying on
// the table, its seen side (-z) up, its centre `centre` in world.
struct EyeInHandCell {
  Scene scene;
  int arm = 0;
  Pose world_from_board;
  Eigen::Vector3d centre;
};

EyeInHandCell MakeEyeInHandCell(const Settings& st) {
  EyeInHandCell c;
  Scene& s = c.scene;
  s.cell.sessions = {"session_0"};
  SetRobot(&s, st, LengthUnit::kMetre,
           RotationConvention{RotationType::kRotationVectorRad, "", EulerFrame::kIntrinsic});
  c.arm = AddCamera(&s, st, "arm", MountKind::kFlange, ArmIntrinsics(), 0.3, ArmHandEye(), 0.1, 1.2);
  TargetGeometry g;
  g.kind = TargetKind::kChessboard;
  g.cols = 9, g.rows = 6, g.square_m = 0.03;
  c.world_from_board = Translate(0.75, -0.1, 0.0) * RotZ(15) * RotX(180);
  AddTarget(&s, "chessboard", g, Mount{MountKind::kWorld, ""}, OffsetPrior::kFree, std::nullopt,
            c.world_from_board);
  c.centre = c.world_from_board * Eigen::Vector3d(0.12, 0.075, 0);
  return c;
}

Scene BuildEyeInHand(Rng* rng, const Settings& st) {
  EyeInHandCell cell = MakeEyeInHandCell(st);
  Scene& s = cell.scene;
  const int arm = cell.arm;
  const Eigen::Vector3d centre = cell.centre;
  const Pose camera_from_flange = s.mount_from_camera[arm].Inverse();
  AddShots(&s, st.snapshots, "eye-in-hand", [&](int k, int) -> std::optional<Scene::Shot> {
    // One draw per statement: the order of draws is the dataset, and within one expression it would be the
    // compiler's choice (these orders keep the datasets GCC made).
    const double dy = rng->Uniform(-0.03, 0.03), dx = rng->Uniform(-0.03, 0.03);
    const Eigen::Vector3d at = centre + Eigen::Vector3d(dx, dy, 0);
    const Eigen::Vector3d dir = RandomInCone(rng, Eigen::Vector3d::UnitZ(), DegToRad(40));
    const Eigen::Vector3d pos = at + rng->Uniform(0.35, 0.6) * dir;
    Scene::Shot shot;
    shot.id = k;
    shot.world_from_flange =
        LookAt(pos, at, Eigen::Vector3d::UnitX(), DegToRad(rng->Uniform(-90, 90))) * camera_from_flange;
    if (CountVisible(s, arm, shot, [](const Target&) { return true; }) == 1) return shot;
    return std::nullopt;
  });
  return s;
}

// The eye_in_hand cell with its snapshots' rotations in one plane: snapshot 0 is a central pose (the camera
// 0.45 m above the board centre, looking straight down); every other snapshot tilts the flange from it by
// 10-35 deg about an axis in the flange's x-y plane, within kPlanarSpreadDeg of it (no roll about the flange
// z beyond that), pivoting about a point near the board centre at 0.35-0.6 m. The hand-eye is then weakly
// determined where the missing rotations would have pinned it.
constexpr double kPlanarSpreadDeg = 3.0;

Scene BuildEyeInHandPlanar(Rng* rng, const Settings& st) {
  EyeInHandCell cell = MakeEyeInHandCell(st);
  Scene& s = cell.scene;
  const int arm = cell.arm;
  const Pose world_from_board = cell.world_from_board;
  const Eigen::Vector3d centre = cell.centre;
  const Pose camera_from_flange = s.mount_from_camera[arm].Inverse();
  // The board's long side along the image x.
  const Eigen::Vector3d board_x = world_from_board.rotation * Eigen::Vector3d::UnitX();
  const Pose central =
      LookAt(centre + Eigen::Vector3d(0, 0, 0.45), centre, board_x.cross(Eigen::Vector3d::UnitZ()), 0.0) *
      camera_from_flange;
  AddShots(&s, st.snapshots, "planar eye-in-hand", [&](int k, int) -> std::optional<Scene::Shot> {
    Scene::Shot shot;
    shot.id = k;
    if (k == 0) {
      shot.world_from_flange = central;
    } else {
      // One draw per statement: the order of draws is the dataset.
      const double azimuth = rng->Uniform(0, 2 * kPi);
      const double elevation = DegToRad(rng->Uniform(-kPlanarSpreadDeg, kPlanarSpreadDeg));
      const double tilt = DegToRad(rng->Uniform(10, 35));
      const double distance = rng->Uniform(0.35, 0.6);
      const double dx = rng->Uniform(-0.03, 0.03), dy = rng->Uniform(-0.03, 0.03);
      const Eigen::Vector3d axis_in_flange(std::cos(elevation) * std::cos(azimuth),
                                           std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
      const Eigen::Matrix3d tilt_in_flange = Eigen::AngleAxisd(tilt, axis_in_flange).toRotationMatrix();
      // Rotated about the flange's own axis (right), then placed so the camera stays pointed near the board
      // centre at the drawn distance.
      const Eigen::Matrix3d r = central.rotation.toRotationMatrix() * tilt_in_flange;
      const Pose flange(Eigen::Quaterniond(r), Eigen::Vector3d::Zero());
      const Pose camera = flange * s.mount_from_camera[arm];
      const Eigen::Vector3d at = centre + Eigen::Vector3d(dx, dy, 0);
      const Eigen::Vector3d view = camera.rotation * Eigen::Vector3d::UnitZ();
      if (view.z() > -0.5) return std::nullopt;  // not looking down at the table
      const Eigen::Vector3d camera_position = at - distance * view;
      shot.world_from_flange = Pose(camera.rotation, camera_position) * camera_from_flange;
    }
    if (CountVisible(s, arm, shot, [](const Target&) { return true; }) == 1) return shot;
    return std::nullopt;
  });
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
  AddShots(&s, st.snapshots, "eye-to-hand", [&](int k, int) -> std::optional<Scene::Shot> {
    const double dz = rng->Uniform(-0.1, 0.1), dy = rng->Uniform(-0.1, 0.1), dx = rng->Uniform(-0.15, 0.15);
    const Eigen::Vector3d p = look + Eigen::Vector3d(dx, dy, dz);
    const Eigen::Vector3d n = RandomInCone(rng, cam_pos - p, DegToRad(35));
    const Pose world_from_board =
        LookAt(p, p - n, Eigen::Vector3d::UnitZ(), DegToRad(rng->Uniform(-90, 90))) *
        Pose(Eigen::Quaterniond::Identity(), -board_centre);
    Scene::Shot shot;
    shot.id = k;
    shot.world_from_flange = world_from_board * flange_from_board.Inverse();
    if (CountVisible(s, cam, shot, [](const Target&) { return true; }) == 1) return shot;
    return std::nullopt;
  });
  return s;
}

// The rig of the multi_camera scenarios: four cameras on a 1.8 m circle around `centre` (room frame), world =
// cam_0, and the wand board. Returns room_from_camera.
std::vector<Pose> AddFourCameraRig(Scene* s, const Settings& st, const Eigen::Vector3d& centre) {
  s->cell.sessions = {"session_0"};
  s->cell.boards = {"wand"};
  const CameraIntrinsics in = MakeIntrinsics(1280, 800, 900, 900, 640, 400, {-0.05, 0.02, 0, 0, 0});
  std::vector<Pose> room_from_camera;
  for (int i = 0; i < 4; ++i) {
    const double a = DegToRad(45 + 90 * i + (i == 2 ? 8 : 0));
    const Eigen::Vector3d p(1.8 * std::cos(a), 1.8 * std::sin(a), 1.5 + 0.1 * i);
    room_from_camera.push_back(LookAt(p, centre, Eigen::Vector3d::UnitZ()));
  }
  const Pose world_from_room = room_from_camera[0].Inverse();
  for (int i = 0; i < 4; ++i)
    AddCamera(s, st, "cam_" + std::to_string(i), MountKind::kWorld, in, 0.5,
              world_from_room * room_from_camera[i], 0.3, 4.0);
  s->cell.cameras[0].fixed = true;
  s->cell.cameras[0].mount_from_camera = Pose::Identity();
  TargetGeometry g;
  g.kind = TargetKind::kCharuco;
  g.cols = 6, g.rows = 8, g.square_m = 0.04, g.marker_side_m = 0.03, g.dictionary = "DICT_4X4_50";
  AddTarget(s, "wand_board", g, Mount{MountKind::kBoard, "wand"}, OffsetPrior::kFixed, Pose::Identity(),
            Pose::Identity());
  return room_from_camera;
}

const Eigen::Vector3d kRigCentre(0, 0, 0.9);
const Eigen::Vector3d kWandBoardCentre(0.12, 0.16, 0);

// Whether at least 2 of the rig's cameras see the wand at `shot`.
bool TwoCamerasSee(const Scene& s, const Scene::Shot& shot) {
  int cams = 0;
  for (int c = 0; c < 4; ++c) cams += CountVisible(s, c, shot, [](const Target&) { return true; });
  return cams >= 2;
}

Scene BuildMultiCamera(Rng* rng, const Settings& st) {
  Scene s;
  const Eigen::Vector3d& centre = kRigCentre;
  const std::vector<Pose> room_from_camera = AddFourCameraRig(&s, st, centre);
  const Pose world_from_room = room_from_camera[0].Inverse();  // world = camera 0
  AddShots(&s, st.snapshots, "multi-camera", [&](int k, int) -> std::optional<Scene::Shot> {
    const double dz = rng->Uniform(-0.3, 0.3), dy = rng->Uniform(-0.4, 0.4), dx = rng->Uniform(-0.4, 0.4);
    const Eigen::Vector3d p = centre + Eigen::Vector3d(dx, dy, dz);
    const int i = rng->Index(4);
    const Eigen::Vector3d mid = (room_from_camera[i].translation - p).normalized() +
                                (room_from_camera[(i + 1) % 4].translation - p).normalized();
    const Eigen::Vector3d n = RandomInCone(rng, mid, DegToRad(25));
    const Pose room_from_board =
        LookAt(p, p - n, Eigen::Vector3d::UnitZ(), DegToRad(rng->Uniform(-180, 180))) *
        Pose(Eigen::Quaterniond::Identity(), -kWandBoardCentre);
    Scene::Shot shot;
    shot.id = k;
    shot.world_from_board = {world_from_room * room_from_board};
    if (TwoCamerasSee(s, shot)) return shot;
    return std::nullopt;
  });
  return s;
}

// The wand of the moving-board scenarios waved through the rig (room frame), smooth in time: its centre a sum
// of two sinusoids per axis around the rig centre; its face turned between two neighbouring cameras, moving
// on to the next pair every kPairPeriodS (quickly through the camera between them, where only one sees it);
// a wobble of the face and an oscillating roll on top. Random phases; about 0.3 m/s and 0.5 rad/s.
struct WandPath {
  static constexpr double kPairPeriodS = 4.0;
  std::vector<Eigen::Vector3d> cameras;  // positions
  Eigen::Vector3d phase_slow, phase_fast;
  double pair_start = 0, pair_sign = 1, phase_azimuth = 0, phase_elevation = 0, roll = 0, phase_roll = 0;

  Eigen::Vector3d Centre(double t) const {
    const Eigen::Vector3d amplitude_m(0.3, 0.3, 0.2);
    Eigen::Vector3d wave;
    for (int a = 0; a < 3; ++a)
      wave[a] = 0.6 * std::sin(0.9 * t + phase_slow[a]) + 0.4 * std::sin(1.7 * t + phase_fast[a]);
    return kRigCentre + amplitude_m.cwiseProduct(wave);
  }
  // Half-way between the directions from p to cameras j and j + 1.
  Eigen::Vector3d PairMid(const Eigen::Vector3d& p, long j) const {
    const auto& a = cameras[((j % 4) + 4) % 4];
    const auto& b = cameras[(((j + 1) % 4) + 4) % 4];
    return ((a - p).normalized() + (b - p).normalized()).normalized();
  }
  Pose RoomFromBoard(double t) const {
    const Eigen::Vector3d p = Centre(t);
    // Pair schedule: dwell at a pair's mid (zero rate), turn to the next one by a smooth step.
    const double sched = pair_start + pair_sign * t / kPairPeriodS, f = sched - std::floor(sched);
    const long j = static_cast<long>(std::floor(sched));
    const double w = f - std::sin(2 * kPi * f) / (2 * kPi);
    Eigen::Vector3d n = ((1 - w) * PairMid(p, j) + w * PairMid(p, j + 1)).normalized();
    const Eigen::Vector3d across = Eigen::Vector3d::UnitZ().cross(n).normalized();
    n = Eigen::AngleAxisd(DegToRad(10) * std::sin(1.3 * t + phase_azimuth), Eigen::Vector3d::UnitZ()) *
        (Eigen::AngleAxisd(DegToRad(8) * std::sin(1.1 * t + phase_elevation), across) * n);
    return LookAt(p, p - n, Eigen::Vector3d::UnitZ(), roll + 0.5 * std::sin(0.8 * t + phase_roll)) *
           Pose(Eigen::Quaterniond::Identity(), -kWandBoardCentre);
  }
};

WandPath RandomWandPath(Rng* rng, const std::vector<Pose>& room_from_camera) {
  WandPath w;
  for (const Pose& c : room_from_camera) w.cameras.push_back(c.translation);
  // One draw per statement: the order of draws is the dataset.
  for (int a = 0; a < 3; ++a) w.phase_slow[a] = rng->Uniform(0, 2 * kPi);
  for (int a = 0; a < 3; ++a) w.phase_fast[a] = rng->Uniform(0, 2 * kPi);
  w.pair_start = rng->Uniform(0, 4);
  w.pair_sign = rng->Uniform() < 0.5 ? -1 : 1;
  w.phase_azimuth = rng->Uniform(0, 2 * kPi);
  w.phase_elevation = rng->Uniform(0, 2 * kPi);
  w.roll = rng->Uniform(-kPi, kPi);
  w.phase_roll = rng->Uniform(0, 2 * kPi);
  return w;
}

// The multi-camera rig with cam_2's declared lens wrong and declared exact: a model error that the camera's
// pose absorbs (the residuals stay at the noise). The pixels are made with the true lens.
constexpr int kWrongLensCamera = 2;

// cam_2's focal lengths declared 2 % long (918 px for 900 px).
Scene BuildMultiCameraFocal(Rng* rng, const Settings& st) {
  Scene s = BuildMultiCamera(rng, st);
  CameraIntrinsics& declared = s.cell.cameras[kWrongLensCamera].intrinsics;
  s.true_lens[kWrongLensCamera] = declared;
  declared.fx_px *= 1.02, declared.fy_px *= 1.02;
  s.model_error = "cam_2 focal lengths declared 2 % long and exact";
  return s;
}

// cam_2's true lens has the rational term k4 = 0.2 (the 8-coefficient model; 1.5 px RMS from its
// 5-coefficient part over the views), declared with those 5 coefficients.
Scene BuildMultiCameraRational(Rng* rng, const Settings& st) {
  Scene s = BuildMultiCamera(rng, st);
  CameraIntrinsics lens = s.cell.cameras[kWrongLensCamera].intrinsics;
  lens.distortion.resize(8, 0.0);
  lens.distortion[5] = 0.2;
  s.true_lens[kWrongLensCamera] = lens;
  s.model_error = "cam_2 lens has k4 = 0.2 (8 coefficients), declared with 5";
  return s;
}

// The moving wand recorded at 5 Hz: frame n at n * 0.2 s (camera 0's clock) becomes snapshot id n when at
// least 2 cameras see it, until there are st.snapshots; the others are dropped, as a recording would be.
Scene BuildMovingWand(Rng* rng, const Settings& st, std::vector<double> clock_offset_s, double line_time_s) {
  Scene s;
  const std::vector<Pose> room_from_camera = AddFourCameraRig(&s, st, kRigCentre);
  const Pose world_from_room = room_from_camera[0].Inverse();
  const WandPath path = RandomWandPath(rng, room_from_camera);
  s.world_from_board_at = [world_from_room, path](double t_s) {
    return std::vector<Pose>{world_from_room * path.RoomFromBoard(t_s)};
  };
  s.frame_interval_s = 0.2;
  s.clock_offset_s = std::move(clock_offset_s);
  s.line_time_s = line_time_s;
  for (int n = 0, misses = 0; static_cast<int>(s.shots.size()) < st.snapshots; ++n) {
    Scene::Shot shot;
    shot.id = n;
    shot.time_s = n * s.frame_interval_s;
    shot.world_from_board = s.world_from_board_at(shot.time_s);
    if (TwoCamerasSee(s, shot))
      s.shots.push_back(shot), misses = 0;
    else if (++misses == 2000)
      LOG(FATAL) << "simulator: the moving wand left the rig's view";
  }
  return s;
}

// Unsynchronised cameras: cam_1..cam_3 expose 10, 25 and 40 ms after cam_0 (global shutters).
Scene BuildMultiCameraUnsync(Rng* rng, const Settings& st) {
  return BuildMovingWand(rng, st, {0.0, 0.010, 0.025, 0.040}, 0);
}

// Rolling shutters, cameras in sync: row v exposed 30 us * v after row 0 (800 rows: 24 ms readout).
Scene BuildMultiCameraRolling(Rng* rng, const Settings& st) { return BuildMovingWand(rng, st, {}, 30e-6); }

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

// The kinematic_arm scenario's true model: the UR5e's nominal table with an error in every parameter the
// analysis finds identifiable over generic poses `q` (the aliased ones are taken up by the world and the
// flange mounts and stay nominal): theta offsets 0.1-0.5 deg, alphas 0.02-0.1 deg, a and d 0.5-2 mm, each
// of a random sign.
KinematicModel TrueArm(Rng* rng, const KinematicModel& nominal, const std::vector<std::vector<double>>& q) {
  const KinematicIdentifiability id = AnalyseKinematics(nominal, q, true, true, DegToRad(0.01), 1e-4);
  std::vector<double> dh = nominal.DhParameters();
  for (size_t i = 0; i < dh.size(); ++i) {
    const int p = static_cast<int>(i) % kDhParametersPerJoint;
    const double size = p == 3   ? DegToRad(rng->Uniform(0.1, 0.5))
                        : p == 1 ? DegToRad(rng->Uniform(0.02, 0.1))
                                 : rng->Uniform(0.5e-3, 2e-3);
    const double sign = rng->Uniform() < 0.5 ? -1.0 : 1.0;
    if (id.parameters[i].estimated) dh[i] += sign * size;
  }
  return nominal.WithParameters(dh);
}

// Joint angles near the UR5e's pose over the board (flange pointing down at 0.49 m): shoulder and elbow
// within 25 deg, the wrists within 35 deg.
std::vector<double> ArmAngles(Rng* rng) {
  const double home_deg[6] = {0, -90, 90, -90, -90, 0};
  std::vector<double> q(6);
  for (int j = 0; j < 6; ++j) {
    const double spread = j < 3 ? 25.0 : 35.0;
    q[j] = DegToRad(home_deg[j] + rng->Uniform(-spread, spread));
  }
  return q;
}

// A UR5e with the arm camera over a ChArUco board on the table and a fixed camera above that sees the tool
// grid on the flange; the controller reports joint angles and its nominal model's flange pose, while the arm
// moves by its true model (TrueArm) within its repeatability.
Scene BuildKinematicArm(Rng* rng, const Settings& st) {
  Scene s;
  s.cell.sessions = {"session_0"};
  SetRobot(&s, st, LengthUnit::kMetre,
           RotationConvention{RotationType::kRotationVectorRad, "", EulerFrame::kIntrinsic});
  s.cell.robot.kinematics = Ur5eModel();
  s.cell.robot.joint_unit = AngleUnit::kRadian;
  std::vector<std::vector<double>> generic;
  for (int k = 0; k < 30; ++k) generic.push_back(ArmAngles(rng));
  s.true_kinematics = TrueArm(rng, *s.cell.robot.kinematics, generic);
  // A 1.3 MP arm camera, as a cell built for calibrating the arm would carry.
  const CameraIntrinsics arm_lens = MakeIntrinsics(1280, 1024, 1400, 1400, 640, 512, {-0.1, 0.05, 0, 0, 0});
  const int arm = AddCamera(&s, st, "arm", MountKind::kFlange, arm_lens, 0.3, ArmHandEye(), 0.1, 1.2);
  AddCamera(
      &s, st, "global_0", MountKind::kWorld, KinectIntrinsics(), 1.0,
      LookAt(Eigen::Vector3d(-0.5, -0.9, 1.4), Eigen::Vector3d(-0.5, -0.13, 0.45), Eigen::Vector3d::UnitZ()),
      0.5, 3.5);
  TargetGeometry g;
  g.kind = TargetKind::kCharuco;
  g.cols = 9, g.rows = 7, g.square_m = 0.04, g.marker_side_m = 0.03, g.dictionary = "DICT_5X5_100";
  // Face up (seen from its -z side), its centre under the flange's home pose.
  AddTarget(&s, "charuco", g, Mount{MountKind::kWorld, ""}, OffsetPrior::kFree, std::nullopt,
            Translate(-0.67, 0.01, 0.0) * RotX(180));
  AddToolGrid(&s, 40);
  AddShots(&s, st.snapshots, "kinematic arm", [&](int k, int) -> std::optional<Scene::Shot> {
    Scene::Shot shot;
    shot.id = k;
    shot.joint_angles_rad = ArmAngles(rng);
    Vector6d e;
    e.head<3>() = rng->Normal3(DegToRad(st.robot_noise_deg));
    e.tail<3>() = rng->Normal3(st.robot_noise_mm * 1e-3);
    shot.world_from_flange = ForwardKinematics(*s.true_kinematics, shot.joint_angles_rad) * ExpPose(e);
    if (shot.world_from_flange.translation.z() < 0.2) return std::nullopt;  // clear of the table
    if (SeenPoints(s, arm, shot, 0).size() < 20) return std::nullopt;
    return shot;
  });
  // Held-out poses from the same workspace, and a tool point 150 mm out along the flange z.
  for (int k = 0; k < 50; ++k) s.held_out_joint_angles.push_back(ArmAngles(rng));
  s.tool_point_in_flange = Eigen::Vector3d(0, 0, 0.15);
  return s;
}

}  // namespace

const std::vector<ScenarioDef>& Scenarios() {
  static const std::vector<ScenarioDef> defs = {
      {"paper_cell", 30, BuildPaperCell},
      {"eye_in_hand", 20, BuildEyeInHand},
      {"eye_in_hand_planar", 30, BuildEyeInHandPlanar},
      {"eye_to_hand", 20, BuildEyeToHand},
      {"multi_camera", 50, BuildMultiCamera},
      {"multi_camera_focal", 50, BuildMultiCameraFocal},
      {"multi_camera_rational", 50, BuildMultiCameraRational},
      {"multi_camera_unsync", 50, BuildMultiCameraUnsync},
      {"multi_camera_rolling", 50, BuildMultiCameraRolling},
      {"multi_object", 30, BuildMultiObject},
      {"large_cell", 2000, BuildLargeCell},
      {"kinematic_arm", 40, BuildKinematicArm},
  };
  return defs;
}

}  // namespace cellcal::simulation
