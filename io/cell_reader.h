// Reading cell.yaml (docs/format.md): the cameras with their intrinsics (inline or from an OpenCV or ROS
// file), the targets and their mounts, objects, boards, sessions, the robot and its noise, and the names of
// the other files. Every error names the file, line and field; independent errors are reported together.
#pragma once

#include <string>

#include "io/yaml_field.h"
#include "problems/cell.h"

namespace cellcal {

// The files cell.yaml names (relative to the dataset directory).
struct CellFiles {
  std::string snapshots = "snapshots.csv";
  std::string observations = "observations.csv";
};

// An inline intrinsics map (docs/format.md §3.4): width_px, height_px, fx_px, fy_px, cx_px, cy_px,
// distortion.
CameraIntrinsics ReadInlineIntrinsics(const YamlField& f);

// An arm's kinematic model in cell.yaml's robot.kinematics form (docs/kinematics.md), and the unit its joint
// angles are written in; a result's kinematic_model section has the same form.
KinematicModel ReadKinematics(const YamlField& f, AngleUnit* joint_unit);

// Reads DIR/cell.yaml; throws InputError or InputErrors.
Cell ReadCell(const std::string& dir, CellFiles* files);

// Only the sessions and the robot section of DIR/cell.yaml (what writing the snapshots file needs: cameras'
// intrinsics files need not exist yet); throws InputError naming the field.
Cell ReadCellRobot(const std::string& dir);

}  // namespace cellcal
