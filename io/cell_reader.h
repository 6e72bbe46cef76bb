// Reading cell.yaml (docs/format.md): the cameras with their intrinsics (inline or from an OpenCV or ROS
// file), the targets and their mounts, objects, boards, sessions, the robot and its noise, and the names of
// the other files. Every error names the file, line and field; independent errors are reported together.
#pragma once

#include <string>

#include "problems/cell.h"

namespace cellcal {

// The files cell.yaml names (relative to the dataset directory).
struct CellFiles {
  std::string snapshots = "snapshots.csv";
  std::string observations = "observations.csv";
};

// Reads DIR/cell.yaml; throws InputError or InputErrors.
Cell ReadCell(const std::string& dir, CellFiles* files);

}  // namespace cellcal
