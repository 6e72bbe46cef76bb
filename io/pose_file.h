// One robot pose file, as controllers and tools write them: an OpenCV-style matrix YAML {rows, cols, data} or
// a .csv/.txt file of numbers; 6 values (translation, rotation as cell.yaml robot.poses declares), 7
// (translation, quaternion), 12 (3x4) or 16 (4x4) values of a row-major transform. Used by `cellcal
// import-poses`.
#pragma once

#include <string>
#include <vector>

#include "problems/cell.h"

namespace cellcal {

// The file's pose in the direction and units cell.yaml declares for the robot; throws InputError naming the
// file and the field.
Pose ReadPoseFile(const std::string& path, const Robot& robot);

// One file of many poses, as several public hand-eye sets ship them: a count N, then N row-major 4x4 (or 3x4)
// transforms, numbers separated by spaces, commas or lines; each in the declared direction and length unit.
// Throws InputError naming the file (and the transform) for another shape or a matrix that is not a rotation.
std::vector<Pose> ReadCountedPoseFile(const std::string& path, const Robot& robot);

// The numbers of a matrix YAML's `data` or of a text file, as written (empty for a key-value file); for
// guessing a file's convention (`cellcal init`).
std::vector<double> PoseFileNumbers(const std::string& path);

}  // namespace cellcal
