// The cell model as plain data: cameras and targets mounted on frames (world, flange, objects, free boards),
// robot snapshots grouped in sessions, and the observations that tie them together (MODEL.md). Also the frame
// set that truth files and results share: every frame by name, its parent and its pose in the parent.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "problems/camera_model.h"
#include "problems/geometry.h"
#include "problems/kinematics.h"
#include "problems/targets.h"

namespace cellcal {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

// Covariance over [rotation (rad), translation (m)] of independent axes with these 1-sigmas.
Matrix6d DiagonalPoseCovariance(double sigma_rotation_rad, double sigma_translation_m);

// What a camera or a target is rigidly attached to.
enum class MountKind { kWorld, kFlange, kObject, kBoard };
struct Mount {
  MountKind kind = MountKind::kWorld;
  std::string name;              // object or board name; empty for world and flange
  std::string ToString() const;  // "world", "flange", "object/NAME", "board/NAME"
  bool operator==(const Mount& o) const { return kind == o.kind && name == o.name; }
  // Static within a session (world or object): a fixed camera sees it once per session.
  bool IsStatic() const { return kind == MountKind::kWorld || kind == MountKind::kObject; }
};

// Where the noise of a camera that declares none (`pixel_noise_px: learn`) starts from, px.
constexpr double kLearnedPixelNoiseStartPx = 0.5;

struct Camera {
  std::string name;
  Mount mount;  // world (a global camera) or flange (the arm camera)
  CameraIntrinsics intrinsics;
  double pixel_noise_px = 1.0;  // 1-sigma per image axis
  // `pixel_noise_px: learn`: no value declared; the solve learns it from the data, starting from
  // pixel_noise_px (kLearnedPixelNoiseStartPx), and the verdict has no declaration to compare it with.
  bool pixel_noise_learned = false;
  // Prior on the intrinsics when they are refined jointly (--refine_intrinsics): 1-sigma of fx and fy, of cx
  // and cy (px), and of each distortion coefficient (empty: no prior, the intrinsics are free when refined).
  struct IntrinsicsSigma {
    double focal_px = 0, center_px = 0;
    std::vector<double> distortion;
  };
  std::optional<IntrinsicsSigma> intrinsics_sigma;
  // The intrinsics' full covariance over [fx, fy, cx, cy (px), distortion coefficients], from the
  // intrinsics file (cellcal intrinsics writes it); intrinsics_sigma, when given, takes its place.
  std::optional<Eigen::MatrixXd> intrinsics_covariance;
  // The intrinsics file they were read from (empty: given in cell.yaml), and the images its calibration
  // flagged as outliers and still used (cellcal intrinsics --nodrop_outliers, or too few images to leave
  // them out).
  std::string intrinsics_file;
  std::vector<std::string> intrinsics_flagged_images;
  std::optional<Pose> mount_from_camera;  // an initial guess, or the value when `fixed`
  bool fixed = false;                     // e.g. camera 0 defining `world` in a rig without a robot
};

// The uncertainty of a camera's declared intrinsics, over [fx, fy, cx, cy (px), distortion coefficients]
// (4 + distortion count square): intrinsics_sigma's variances, else the file's covariance; none when neither
// is given. The prior of --refine_intrinsics, and without it the covariance carried into the extrinsics.
std::optional<Eigen::MatrixXd> IntrinsicsCovariance(const Camera& camera);

// A covariance as read from a file: finite, symmetric and positive semi-definite, to 1e-9 of its largest
// diagonal entry.
bool IsCovariance(const Eigen::MatrixXd& m);

// How a target's offset on its mount is known.
enum class OffsetPrior {
  kFree,   // unknown
  kPrior,  // nominal (CAD) value with a placement tolerance
  kFixed,  // known exactly (held at the nominal value)
};

struct Target {
  std::string name;
  TargetGeometry geometry;
  Mount mount;
  std::optional<Pose> mount_from_target;  // nominal (CAD) offset; required for kPrior and kFixed
  OffsetPrior prior = OffsetPrior::kFree;
  double prior_sigma_translation_m = 0;  // kPrior: 1-sigma per axis
  double prior_sigma_rotation_rad = 0;   // kPrior: 1-sigma per axis
  // kPrior: over [rotation (rad), translation (m)] in the target frame.
  Matrix6d PriorCovariance() const {
    return DiagonalPoseCovariance(prior_sigma_rotation_rad, prior_sigma_translation_m);
  }
};

enum class LengthUnit { kMetre, kMillimetre };
enum class AngleUnit { kRadian, kDegree };
inline double MetresPerUnit(LengthUnit u) { return u == LengthUnit::kMetre ? 1.0 : 1e-3; }

// How rotations are written in a file.
enum class RotationType {
  kQuaternionWxyz,
  kQuaternionXyzw,
  kRotationVectorRad,
  kRotationVectorDeg,
  kEulerRad,
  kEulerDeg
};
struct RotationConvention {
  RotationType type = RotationType::kQuaternionWxyz;
  std::string euler_sequence;  // for Euler types
  EulerFrame euler_frame = EulerFrame::kIntrinsic;
  int NumValues() const {
    return type == RotationType::kQuaternionWxyz || type == RotationType::kQuaternionXyzw ? 4 : 3;
  }
};

// What the reported poses are: world_from_flange (base to flange, as most controllers report it), or its
// inverse.
enum class PoseDirection { kWorldFromFlange, kFlangeFromWorld };

struct Robot {
  bool present = false;
  double noise_translation_m = 0;  // 1-sigma per axis of the reported flange pose (repeatability)
  double noise_rotation_rad = 0;
  // The full covariance of a reported flange pose, over [rotation (rad), translation (m)] in the flange
  // frame, when declared; it then replaces the per-axis sigmas.
  std::optional<Matrix6d> noise_covariance;
  Matrix6d NoiseCovariance() const;
  bool IsExact() const { return NoiseCovariance().isZero(0); }  // the reported poses are taken as exact
  LengthUnit pose_length_unit = LengthUnit::kMetre;             // how snapshots.csv writes the flange poses
  RotationConvention pose_rotation;
  PoseDirection pose_direction = PoseDirection::kWorldFromFlange;
  // The arm's kinematic model (cell.yaml robot.kinematics), where declared, and the unit snapshots.csv writes
  // its joint angles in (robot.kinematics.joint_unit).
  std::optional<KinematicModel> kinematics;
  AngleUnit joint_unit = AngleUnit::kRadian;
};

struct Cell {
  int format_version = 1;
  std::vector<Camera> cameras;
  std::vector<Target> targets;
  std::vector<std::string> objects;
  std::vector<std::string> boards;
  std::vector<std::string> sessions;
  Robot robot;

  int CameraIndex(const std::string& name) const;  // -1 if absent
  int TargetIndex(const std::string& name) const;
  int SessionIndex(const std::string& name) const;
};

struct Snapshot {
  int id = 0;
  int session = 0;                                 // index into Cell::sessions
  std::optional<Pose> measured_world_from_flange;  // as reported by the robot controller
  // The numbers snapshots.csv holds for it (tx, ty, tz, r1..), so that they can be read again under another
  // convention; empty for a dataset made in memory.
  std::vector<double> reported_values;
  // When it was taken, s (snapshots.csv's optional time_s column): the clock a moving board's motion is
  // interpolated on to estimate the cameras' clock offsets.
  std::optional<double> time_s;
  // The joint angles the controller reported (rad, one per joint of the kinematic model), where snapshots.csv
  // has the joint columns; empty otherwise.
  std::vector<double> joint_angles_rad;
};

struct Observation {
  int snapshot = 0;  // index into Dataset::snapshots
  int camera = 0;    // index into Cell::cameras
  int target = 0;    // index into Cell::targets
  int point = 0;     // point id within the target
  double u_px = 0, v_px = 0;
};

struct Dataset {
  Cell cell;
  std::vector<Snapshot> snapshots;
  std::vector<Observation> observations;
  int SnapshotIndex(int id) const;  // -1 if absent
};

// The dataset without the snapshots no observation refers to (observations re-indexed); `dropped`, when
// given, receives their ids. A snapshot nothing sees carries only its robot reading: nothing to estimate
// from, and left in it would only cost (docs/format.md §5).
Dataset WithoutUnobservedSnapshots(Dataset dataset, std::vector<int>* dropped = nullptr);

// ----- Frames shared by truth files and results -----
enum class FrameKind { kCamera, kHandEye, kTarget, kObject, kFlange, kBoard };
const char* FrameKindName(FrameKind kind);

struct Frame {
  std::string name;  // unique; see the *FrameName helpers
  FrameKind kind = FrameKind::kCamera;
  std::string parent;  // "world", "flange", "object/NAME", ...
  Pose parent_from_frame;
  // Covariance over [rotation (rad), translation (m)], both in the parent frame: pose' = (Exp(theta) R, t +
  // dt) (docs/uncertainty.md). Results carry it; truth files do not.
  std::optional<Matrix6d> covariance;
};

// Frame names: "camera/NAME", "target/NAME", "object/NAME@SESSION", "flange@SNAPSHOT_ID",
// "board/NAME@SNAPSHOT_ID".
std::string CameraFrameName(const std::string& camera);
std::string TargetFrameName(const std::string& target);
std::string ObjectFrameName(const std::string& object, const std::string& session);
std::string FlangeFrameName(int snapshot_id);
std::string BoardFrameName(const std::string& board, int snapshot_id);

struct FrameSet {
  std::vector<Frame> frames;
  const Frame* Find(const std::string& name) const;
};

// An injected outlier, as the simulator records it in truth.yaml.
struct OutlierRecord {
  int snapshot_id = 0;
  std::string camera, target;  // `target` is the label in the observation file
  int point = 0;
  std::string kind;  // "wrong_pixel" or "swapped_id"
};

struct Truth {
  FrameSet frames;
  std::vector<OutlierRecord> outliers;
  std::map<std::string, std::string> provenance;  // scenario, seed, overrides ...
  std::map<std::string, double>
      pixel_noise_px;  // simulated noise per camera (may differ from the declared one)
  // The arm's DH parameters by label (KinematicModel::ParameterLabel: JOINT.a_m, JOINT.alpha_rad, ...): the
  // true ones of a simulation, the calibrated ones of a result; empty without a kinematic model.
  std::map<std::string, double> kinematics;
};

}  // namespace cellcal
