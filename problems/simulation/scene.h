// The simulator's scene (internal to the simulation library): what a scenario builder decides (the cell as
// declared, the true poses of every frame, the snapshots, and for a moving board its trajectory, the cameras'
// clock offsets and rolling shutter), and the helpers the builders and the observation model share: cameras
// and targets added with their truth, box faces, random directions, and which points a camera sees.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "problems/cell.h"
#include "problems/random.h"

namespace cellcal::simulation {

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
    double time_s = 0;                   // moving boards: when the shot is taken, on camera 0's clock
    // kinematic_arm: the joint angles (rad) the controller reports; its reported flange pose is then the
    // declared (nominal) model's forward kinematics of them, and world_from_flange the true model's
    // with the repeatability.
    std::vector<double> joint_angles_rad;
  };
  std::vector<Shot> shots;
  std::vector<double> pixel_noise_px;  // simulated, per camera
  // Moving boards (multi_camera_unsync, multi_camera_rolling): the true pose of every board at time t_s; a
  // shot's world_from_board is this at its time_s. Empty: the boards stand still while a shot is exposed.
  std::function<std::vector<Pose>(double t_s)> world_from_board_at;
  // Moving boards: shot id n is the recording's frame n, taken at n * frame_interval_s.
  double frame_interval_s = 0;
  // Model errors the engine does not model, used with world_from_board_at: camera c exposes a shot at time_s
  // + clock_offset_s[c] (empty: all 0), and with a rolling shutter image row v at line_time_s * v later.
  std::vector<double> clock_offset_s;
  double line_time_s = 0;
  // A declared lens that is not the true one (multi_camera_focal, multi_camera_rational): camera c's pixels
  // are made with true_lens[c], while cell.yaml declares cell.cameras[c].intrinsics as exact. Empty: every
  // camera's declared lens is the truth.
  std::map<int, CameraIntrinsics> true_lens;
  std::string model_error;  // what is wrong in such a scene, for the truth's provenance
  // kinematic_arm: the arm's true kinematic model (cell.robot.kinematics declares the nominal one), held-out
  // poses' joint angles and the tool point (Simulation's).
  std::optional<KinematicModel> true_kinematics;
  std::vector<std::vector<double>> held_out_joint_angles;
  Eigen::Vector3d tool_point_in_flange = Eigen::Vector3d::Zero();
};

struct Settings {
  double robot_noise_mm, robot_noise_deg, marker_noise_mm, marker_noise_deg, outliers;
  std::optional<double> pixel_noise_px;
  int snapshots;
};

// A scenario: its name, its default number of snapshots and the builder of its scene.
struct ScenarioDef {
  std::string name;
  int default_snapshots;
  std::function<Scene(Rng*, const Settings&)> build;
};
const std::vector<ScenarioDef>& Scenarios();

CameraIntrinsics MakeIntrinsics(
    int w, int h, double fx, double fy, double cx, double cy, std::vector<double> d);
// Kinect-class global camera (Schmidt & Wang 2013).
CameraIntrinsics KinectIntrinsics();
// The arm camera of the second source report.
CameraIntrinsics ArmIntrinsics();
Pose RotZ(double deg);
Pose RotX(double deg);
Pose Translate(double x, double y, double z);

// `nominal_noise_px` is the scenario's noise for this camera; --pixel_noise overrides it. Returns its index.
int AddCamera(Scene* s,
              const Settings& st,
              const std::string& name,
              MountKind mount,
              const CameraIntrinsics& in,
              double nominal_noise_px,
              const Pose& mount_from_camera,
              double min_range_m,
              double max_range_m);
// Adds a target; `cad` is the nominal offset, `truth` the true one.
void AddTarget(Scene* s,
               const std::string& name,
               const TargetGeometry& g,
               const Mount& mount,
               OffsetPrior prior,
               const std::optional<Pose>& cad,
               const Pose& truth,
               double sigma_t_m = 0,
               double sigma_r_rad = 0);
TargetGeometry Marker(const std::string& dict, int id, double side_m);

// A face of a box: its centre, and a marker frame with z along the outward normal and y up (top: y along +y).
struct Face {
  Eigen::Vector3d centre;
  Eigen::Matrix3d rotation;  // columns: face x, face y, normal
};
// `which`: top, -x, +x, -y or +y.
Face BoxFace(const Eigen::Vector3d& size, const std::string& which);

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
                      double side_m);

// Unit vector within `max_angle_rad` of `axis`, uniform on the spherical cap.
Eigen::Vector3d RandomInCone(Rng* rng, const Eigen::Vector3d& axis, double max_angle_rad);

// The target's pose in the world when image row `row_px` is exposed (a rolling shutter).
using PoseAtRow = std::function<Pose(double row_px)>;

// Points of a target seen by a camera with pose world_from_camera, the target at world_from_target: (point
// id, noise-free pixel) of the points a detector would report. With `rolling`, each point is where the
// target is when the point's own row is exposed (world_from_target: at row 0).
std::vector<std::pair<int, Eigen::Vector2d>> VisiblePoints(const Camera& cam,
                                                           const std::pair<double, double>& range,
                                                           const Pose& world_from_camera,
                                                           const Target& target,
                                                           const Pose& world_from_target,
                                                           const PoseAtRow& rolling = nullptr);

// The true pose of a mount at a shot (the identity for the world): the scene's side of the mount chain, used
// while the scene is being built, before the dataset it becomes exists.
Pose WorldFromMount(const Scene& s, const Mount& m, const Scene::Shot& shot);
// The points of target `target` that camera `camera` reports at `shot` (VisiblePoints with the scene's
// poses; a moving board where it is when this camera exposes each point).
std::vector<std::pair<int, Eigen::Vector2d>> SeenPoints(const Scene& s,
                                                        int camera,
                                                        const Scene::Shot& shot,
                                                        int target);
// How many targets selected by `which` camera `camera` sees at `shot`.
int CountVisible(const Scene& s,
                 int camera,
                 const Scene::Shot& shot,
                 const std::function<bool(const Target&)>& which);

}  // namespace cellcal::simulation
