// The scenarios of the simulator (see simulator.h): paper_cell, eye_in_hand, eye_to_hand, multi_camera,
// multi_object and large_cell, each a builder that lays out the cell and the true poses of its frames.
#include <glog/logging.h>

#include <cmath>
#include <functional>
#include <optional>
#include <stdexcept>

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
  AddShots(&s, st.snapshots, "multi-camera", [&](int k, int) -> std::optional<Scene::Shot> {
    const double dz = rng->Uniform(-0.3, 0.3), dy = rng->Uniform(-0.4, 0.4), dx = rng->Uniform(-0.4, 0.4);
    const Eigen::Vector3d p = centre + Eigen::Vector3d(dx, dy, dz);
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
    if (cams >= 2) return shot;
    return std::nullopt;
  });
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

}  // namespace

const std::vector<ScenarioDef>& Scenarios() {
  static const std::vector<ScenarioDef> defs = {
      {"paper_cell", 30, BuildPaperCell},     {"eye_in_hand", 20, BuildEyeInHand},
      {"eye_to_hand", 20, BuildEyeToHand},    {"multi_camera", 50, BuildMultiCamera},
      {"multi_object", 30, BuildMultiObject}, {"large_cell", 2000, BuildLargeCell},
  };
  return defs;
}

}  // namespace cellcal::simulation
