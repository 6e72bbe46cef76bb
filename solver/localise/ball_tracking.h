// The `ball_tracking` scenario of the second source report (3-D localisation of a ball with several cameras,
// docs/localisation.md): two to four fixed cameras with the report's camera as their preset, a ball thrown
// through the workspace (a parabola under gravity) and seen at a frame rate, its detections with pixel noise,
// and a calibration of the cameras off the truth by a draw of its covariance. The Monte Carlo study checks
// the triangulation against the Cramer-Rao bound and its covariance by the NEES, with the cameras known and
// with their calibration uncertainty, and runs the report's pairwise ray intersection on the same data.
#pragma once

#include <cstdint>
#include <vector>

#include "solver/localise/triangulation.h"

namespace cellcal {

struct BallTrackingOptions {
  int cameras = 3;  // 2 to 4
  int frames = 27;  // frames over the throw (27 at 30 fps: 0.87 s)
  double fps = 30;  // frames per second; frame k is at k / fps
  // Per camera, its clock's offset: camera c's frame k sees the ball at k / fps + offset (s); missing = 0.
  std::vector<double> time_offsets_s;
  double pixel_noise_px = 0.5;               // 1-sigma per axis of a detected ball centre
  double camera_translation_sigma_mm = 1.0;  // the calibration's 1-sigma per axis of each camera position
  double camera_rotation_sigma_deg = 0.05;   // and of its orientation
  double ball_radius_m = 0.035;
  int threads = 0;            // RunBallTrackingMonteCarlo's trials run in parallel (0 = all cores)
  std::string Check() const;  // empty when valid, else what is wrong
};

struct TruePoint {
  std::string id;
  long frame = 0;
  double time_s = 0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
};

struct BallTrackingSimulation {
  BallTrackingOptions options;
  Calibration truth;                  // the true cameras, with the calibration's covariance
  Calibration calibration;            // the cameras as calibrated: off the truth by a draw of that covariance
  std::vector<Detection> detections;  // of the ball's centre, with pixel noise; in the image only
  std::vector<TruePoint> trajectory;  // at the frames' nominal times k / fps
  // Where the ball is in every camera's frame k: [camera][k], at k / fps + that camera's time offset.
  std::vector<std::vector<Eigen::Vector3d>> seen_at;
};

// The report's camera (fx 595.4996, fy 596.40136, cx 310.64632, cy 236.42889, 640 x 480, its distortion).
CameraIntrinsics ReportCamera();

BallTrackingSimulation SimulateBallTracking(uint64_t seed, const BallTrackingOptions& options);

// The report's method: each pair of cameras' rays (undistorted, through K^-1 and the extrinsics) intersected
// at the midpoint of their common perpendicular, the pairs averaged; no refinement, no weights.
std::optional<Eigen::Vector3d> PairwiseRayIntersection(const std::vector<TriangulationView>& views);

struct LocalisationStatistics {
  long points = 0, rays = 0, failed = 0;  // over all trials
  double rmse_mm = 0;                     // RMS of the 3-D error's norm
  double crb_mm = 0;                      // sqrt of the mean trace of the Cramer-Rao bound at the truth
  double predicted_mm = 0;                // sqrt of the mean trace of the reported covariance
  double anees_per_dof = 0, anees_low = 0, anees_high = 0;  // NEES / 3 and its 95 % interval
  double anees_dof = 0;         // degrees of freedom the interval assumes (see docs/localisation.md)
  double baseline_rmse_mm = 0;  // the report's pairwise ray intersection on the same detections
};

struct BallTrackingMonteCarlo {
  int trials = 0;
  LocalisationStatistics known_cameras;      // the true cameras, taken as exact
  LocalisationStatistics uncertain_cameras;  // the calibrated cameras, their covariance propagated
};

// Trial i uses seed + i; the trials run on options.threads threads.
BallTrackingMonteCarlo RunBallTrackingMonteCarlo(const BallTrackingOptions& options,
                                                 int trials,
                                                 uint64_t seed);

}  // namespace cellcal
