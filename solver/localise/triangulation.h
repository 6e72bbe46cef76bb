// Triangulation of points seen by several calibrated cameras (docs/localisation.md): a linear estimate (DLT
// over every view, on undistorted normalised coordinates), then weighted Gauss-Newton through the project's
// projection and distortion model, with each view's pixel noise and, propagated through the projection, the
// uncertainty of that camera's pose in the world (its calibration covariance, and for a camera on the flange
// the robot's pose noise). The 3x3 covariance of each point is split into the part of the pixels and the part
// of the cameras. Views inconsistent with the others beyond k sigma are left out and named; a point seen by
// one camera only is a ray, never a point.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "problems/camera_model.h"
#include "problems/cell.h"
#include "problems/geometry.h"

namespace cellcal {

// One camera's view of the point.
struct TriangulationView {
  std::string camera;                            // for the output and messages
  const CameraIntrinsics* intrinsics = nullptr;  // owned by the caller
  Pose world_from_camera;
  // Covariance of world_from_camera, 6x6 over [rotation (rad); translation (m)] in the world frame
  // (docs/uncertainty.md §2: R' = Exp(theta) R, t' = t + dt); zero for a camera taken as exact.
  Matrix6d pose_covariance = Matrix6d::Zero();
  double pixel_sigma_px = 1.0;  // 1-sigma per image axis of the detection
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();
};

struct TriangulationOptions {
  // A view whose reprojection error exceeds this many sigmas (Mahalanobis, under its pixel and camera
  // covariance) is left out while at least two views remain that agree.
  double gate_sigmas = 5.0;
  // Weight each view by its pixel noise and its camera's pose covariance (the estimate that is efficient when
  // the cameras are uncertain); false: by the pixel noise alone, the cameras' part still reported.
  bool weight_by_calibration = true;
  int max_iterations = 50;
};

struct TriangulatedPoint {
  enum class Status {
    kPoint,         // two or more views agree
    kRay,           // one view: origin (the camera centre) and direction, no position
    kInconsistent,  // two views that disagree beyond the gate, with no third to tell which is wrong
    kFailed,        // no estimate: every view behind its camera, or the views are parallel
  };
  Status status = Status::kFailed;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();     // the point (or the ray's origin), world frame
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();      // the ray's unit direction (kRay)
  Eigen::Matrix3d covariance_m2 = Eigen::Matrix3d::Zero();  // total
  Eigen::Matrix3d covariance_pixels_m2 = Eigen::Matrix3d::Zero();   // the pixel noise's part
  Eigen::Matrix3d covariance_cameras_m2 = Eigen::Matrix3d::Zero();  // the cameras' poses' part
  std::vector<int> used, gated;           // indices of the views used and of those left out
  std::vector<double> view_error_sigmas;  // per view given: its reprojection error in sigmas (Mahalanobis)
  double rms_px = 0;                      // RMS per image axis of the used views' reprojection errors
  int iterations = 0;
  std::string message;  // why, for kFailed and kInconsistent
};

const char* StatusName(TriangulatedPoint::Status status);

TriangulatedPoint TriangulatePoint(const std::vector<TriangulationView>& views,
                                   const TriangulationOptions& options = {});

// The covariance of world_from_camera for a camera on the flange: the hand-eye covariance (flange frame, the
// same convention) and the reported flange pose's noise (robot.noise: [rotation; translation] in the flange
// frame, applied on the right as the simulator does), both carried into the world frame.
Matrix6d FlangeCameraCovariance(const Pose& world_from_flange,
                                const Pose& flange_from_camera,
                                const Matrix6d& hand_eye_covariance,
                                const Matrix6d& robot_covariance);

// The inverse Fisher information of a point at `point_m` seen by `views` (their uv ignored) with their pixel
// noise and, when `with_cameras`, their pose covariance as a random error: the Cramer-Rao bound of its
// position, m^2.
Eigen::Matrix3d TriangulationBound(const std::vector<TriangulationView>& views,
                                   const Eigen::Vector3d& point_m,
                                   bool with_cameras);

// A calibration as the localisation uses it (read from a result file by io/localisation_io.h): every camera
// with its mount (world or flange), its pose in the mount, that pose's covariance and its intrinsics.
struct CalibratedCamera {
  std::string name;
  bool on_flange = false;                  // mount_from_camera is flange_from_camera (the hand-eye)
  Pose mount_from_camera;                  // world_from_camera for a fixed camera
  Matrix6d covariance = Matrix6d::Zero();  // of mount_from_camera (docs/uncertainty.md §2); zero: not given
  bool has_covariance = false;
  CameraIntrinsics intrinsics;
  double pixel_noise_px = 0;  // the calibration's pixel noise of the camera (0: not given)
};

struct Calibration {
  std::string source;  // the file, for messages
  std::vector<CalibratedCamera> cameras;
  Matrix6d robot_covariance = Matrix6d::Zero();  // of a reported flange pose ([rotation rad; translation m])
  int Find(const std::string& camera) const;     // -1 if absent
};

// One 2-D detection of a point: which point (`id`) at which frame, in which camera.
struct Detection {
  std::string id;
  long frame = 0;
  double time_s = 0;
  int camera = 0;  // index into Calibration::cameras
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();
  std::optional<Pose> world_from_flange;  // required for a camera on the flange
  int line = 0;                           // in its file, for messages
};

struct LocalisationOptions {
  TriangulationOptions triangulation;
  bool camera_uncertainty = true;  // the cameras' covariance in the weights and in the reported one
  std::optional<double>
      pixel_noise_px;  // every detection's 1-sigma (else each camera's from the calibration)
  int threads = 0;     // groups triangulated in parallel (0 = all cores)
};

struct LocalisedPoint {
  std::string id;
  long frame = 0;
  double time_s = 0;
  TriangulatedPoint point;
  std::vector<std::string> cameras;  // of the views, in the order of the indices in `point`
};

// Groups the detections by (id, frame), in order of frame then id, and triangulates each group.
std::vector<LocalisedPoint> Localise(const Calibration& calibration,
                                     const std::vector<Detection>& detections,
                                     const LocalisationOptions& options);

// The views of one group of detections (their camera poses in the world, covariances and pixel noise).
std::vector<TriangulationView> ViewsOf(const Calibration& calibration,
                                       const std::vector<const Detection*>& group,
                                       const LocalisationOptions& options);

}  // namespace cellcal
