// The scenario simulator: builds a cell with known ground truth (paper_cell, eye_in_hand,
// eye_in_hand_planar, eye_to_hand, multi_camera, multi_camera_focal, multi_camera_rational,
// multi_camera_unsync, multi_camera_rolling, multi_object, large_cell, kinematic_arm), decides which points
// each camera sees, and adds pixel, robot and marker-placement noise and outliers. Pure data in, data out;
// writing to disk is io/'s job.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "problems/cell.h"

namespace cellcal {

struct SimulationOverrides {
  std::optional<double> pixel_noise_px;  // every camera's pixel noise (0: noise-free pixels)
  std::optional<double> robot_noise_mm;  // robot repeatability, 1-sigma per axis
  std::optional<double> robot_noise_deg;
  std::optional<double> marker_noise_mm;  // marker placement error around CAD, 1-sigma per axis
  std::optional<double> marker_noise_deg;
  std::optional<double> outliers;  // fraction of point observations made outliers, in [0, 0.5]
  std::optional<int> snapshots;    // number of snapshots (multi_object: per session)
  // Every camera's declared intrinsics off the truth by a draw of this 1-sigma (px) on fx, fy, cx, cy (and
  // 1e-3 on each distortion coefficient), and declared with that sigma (intrinsics_sigma): the pixels are
  // made with the true intrinsics. None: the declared intrinsics are the truth and carry no sigma.
  std::optional<double> intrinsics_sigma_px;
};

struct Simulation {
  Dataset dataset;
  Truth truth;
  // Every camera's true intrinsics (the dataset declares them off the truth with intrinsics_sigma_px, and
  // multi_camera_focal and multi_camera_rational declare cam_2's lens wrong).
  std::vector<CameraIntrinsics> intrinsics;
  // Moving-board scenarios (multi_camera_unsync, multi_camera_rolling): the true pose of every board (in
  // cell.boards' order) at time t_s on camera 0's clock; snapshot id n is at n * frame_interval_s (in
  // truth.provenance). Empty for the others, whose boards stand still while a snapshot is exposed.
  std::function<std::vector<Pose>(double t_s)> world_from_board_at;
  // kinematic_arm: the arm's true kinematic model (the dataset declares the nominal one), joint angles of
  // further poses from the same workspace that no snapshot has (to test a calibrated model on), and a tool
  // point on the flange (m) its accuracy is measured at.
  std::optional<KinematicModel> true_kinematics;
  std::vector<std::vector<double>> held_out_joint_angles;
  Eigen::Vector3d tool_point_in_flange = Eigen::Vector3d::Zero();
};

const std::vector<std::string>& ScenarioNames();

// Throws std::invalid_argument for an unknown scenario or an override out of range (the message names it).
Simulation Simulate(const std::string& scenario, uint64_t seed, const SimulationOverrides& overrides);

// Visibility rules shared by the simulator and its tests.
constexpr double kMaxViewAngleDeg = 75.0;  // between a target's front normal and the line of sight
constexpr double kImageMarginPx = 5.0;     // a point must project this far inside the image border

}  // namespace cellcal
