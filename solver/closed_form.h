// Closed-form building blocks shared by the initialisation and the averaging baseline: PnP with OpenCV (IPPE
// for planar point sets, keeping the planar flip while it is plausible; SQPnP otherwise; refined by LM),
// OpenCV's closed-form hand-eye, a hand-eye robust to outliers and planar flips (RANSAC over snapshots), and
// pose averages. The thresholds are those of InitOptions, each with its reason.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "problems/camera_model.h"
#include "problems/cell_problem.h"
#include "problems/geometry.h"

namespace cellcal {

struct InitOptions {
  // A first value need not be exact: a PnP solution is accepted while it explains the pixels to within
  // max(min_pnp_rms_px, pnp_rms_sigmas x the camera's sigma); a wrong planar flip or a swapped id does far
  // worse.
  double min_pnp_rms_px = 3.0;
  double pnp_rms_sigmas = 6.0;
  // IPPE's second (flipped) planar solution is kept while its RMS is below flip_rms_factor x the best RMS +
  // flip_rms_offset_px: far away, both explain the pixels alike and only the other views can tell.
  double flip_rms_factor = 3.0;
  double flip_rms_offset_px = 1.0;
  // A planar target's PnP tries OpenCV's iterative method too only where IPPE's refined best leaves an RMS
  // above this (px).
  double planar_fit_rms_px = 3.0;
  // Solutions closer than this are one minimum found by several PnP methods.
  double same_solution_deg = 0.5;
  double same_solution_relative = 1e-3;
  // Hand-eye RANSAC: a snapshot agrees with a candidate when its implied constant is this close to the
  // median's (planar flips are tens of degrees off, noise a fraction of a degree and a few millimetres).
  double hand_eye_inlier_deg = 2.0;
  double hand_eye_inlier_m = 0.01;
  int hand_eye_trials = 200;       // triples tried; with 8 snapshots or fewer, hand_eye_trials_few
  int hand_eye_trials_few = 300;   // few snapshots: more of their (solution) combinations are worth a try
  int min_hand_eye_snapshots = 3;  // two motions about non-parallel axes need three snapshots
  // OpenCV's hand-eye methods use every pair of motions: an even subsample of this many poses is plenty for a
  // first value and keeps a 2000-snapshot cell fast.
  int hand_eye_max_poses = 40;
  // Robust averages: samples within this many times the inner quarter's spread are inliers, never tighter
  // than the floors (noise-free data would otherwise reject everything but the medoid).
  double average_spread_factor = 4.0;
  double average_rotation_floor_deg = 2.0;
  double average_translation_floor_m = 0.005;
  // The medoid of this many rotations is as good a centre as that of all of them.
  int medoid_max_samples = 200;
  int threads = 0;  // images measured (PnP) in parallel (0 = all cores)
};

// RMS reprojection error (px) of points under camera_from_points; 1e9 when a point is behind the camera.
double ReprojectionRms(const CameraIntrinsics& intrinsics,
                       const Pose& camera_from_points,
                       const std::vector<Eigen::Vector3d>& points,
                       const std::vector<Eigen::Vector2d>& pixels);

// camera_from_points solutions with their RMS reprojection error (px), best first; empty when PnP fails.
std::vector<std::pair<Pose, double>> SolvePnp(const CameraIntrinsics& intrinsics,
                                              const std::vector<Eigen::Vector3d>& points,
                                              const std::vector<Eigen::Vector2d>& pixels,
                                              const InitOptions& options = InitOptions());

// PnP of a group of targets whose points are given in one frame: all together when they agree; otherwise (a
// swapped id, a bad corner) the largest consistent set of targets, found by trying each target's own
// solutions. Solutions whose RMS exceeds `max_rms_px` are refused.
std::vector<std::pair<Pose, double>> SolveGroupPnp(const CameraIntrinsics& intrinsics,
                                                   double max_rms_px,
                                                   const std::vector<std::vector<Eigen::Vector3d>>& points,
                                                   const std::vector<std::vector<Eigen::Vector2d>>& pixels,
                                                   const InitOptions& options = InitOptions());

// Why these robot poses cannot determine a hand-eye transform, in words: a single snapshot, no rotation
// between them, or rotations about one axis only (the translation along it is then free). Empty when they
// can.
std::string DegenerateMotion(const std::vector<Pose>& world_from_flange);

// The robot's reported flange poses of the snapshots in which `camera` saw anything, in snapshot order.
std::vector<Pose> ReportedFlangePosesSeenBy(const CellProblem& problem, int camera);

// base_from_gripper[i] * X * camera_from_target[i] = const, by OpenCV's calibrateHandEye (Park, Daniilidis,
// Horaud, Tsai; the most self-consistent wins). False when none gives a finite answer.
bool ClosedFormHandEye(const std::vector<Pose>& base_from_gripper,
                       const std::vector<Pose>& camera_from_target,
                       Pose* x,
                       const InitOptions& options = InitOptions());

// The same from the pairs of snapshots (Park and Martin's AX = XB, the rotation by Procrustes over the pairs'
// rotation vectors, then the translation by least squares; at most hand_eye_max_poses snapshots, spread):
// microseconds where OpenCV's four methods take milliseconds. False with fewer than three snapshots or
// rotations about one axis only.
bool MotionPairsHandEye(const std::vector<Pose>& base_from_gripper,
                        const std::vector<Pose>& camera_from_target,
                        Pose* x,
                        const InitOptions& options = InitOptions());

// The same robust to outliers and planar flips: each snapshot may offer several PnP solutions. RANSAC over
// triples of snapshots, refitted on the inliers with each snapshot's most consistent solution, each fit by
// the motion pairs (OpenCV's methods where they fail). Deterministic.
bool RansacHandEye(const std::vector<Pose>& base_from_gripper,
                   const std::vector<std::vector<Pose>>& camera_from_target,
                   Pose* x,
                   const InitOptions& options = InitOptions());

// Robust average of pose samples: the rotation medoid, then the mean of the samples close to it.
Pose RobustAveragePose(const std::vector<Pose>& samples, const InitOptions& options = InitOptions());

// Mean translation and normalised quaternion average (signs aligned to the first), as the baseline averages.
Pose MeanPose(const std::vector<Pose>& samples);

}  // namespace cellcal
