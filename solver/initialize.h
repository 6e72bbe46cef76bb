// Automatic initialisation: a first value for every unknown frame of a dataset, from no initial guess.
// Per image and target group, PnP (IPPE for planar targets, both solutions kept); closed-form hand-eye
// (OpenCV calibrateHandEye) for an arm camera looking at a static scene and for a fixed camera looking at a
// target on the flange; then propagation outward from what is known (world, the robot's flange poses, fixed
// cameras, CAD offsets), each frame a robust average (rotation medoid, inliers averaged) of its measurements.
// Guesses given in the dataset are used when present. Frames that nothing determines are reported by name.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "problems/cell.h"

namespace cellcal {

// The unknowns of a dataset and which of them are held constant; names are the frame names of cell.h.
struct FrameInfo {
  std::string name;
  FrameKind kind;
  std::string parent;
  bool constant = false;      // fixed camera, fixed offset, exact robot
  bool per_snapshot = false;  // flange or board pose
};
std::vector<FrameInfo> UnknownFrames(const Dataset& dataset);

struct Initialization {
  std::map<std::string, Pose> poses;      // every frame that could be initialised
  std::vector<std::string> undetermined;  // frames nothing determines, each with the reason
  std::vector<std::string> log;           // how each frame was found, for --verbose
};

Initialization Initialize(const Dataset& dataset, const std::vector<bool>& dropped_observations = {});

// Robust average of pose samples: the rotation medoid, then the mean of the samples close to it.
Pose RobustAveragePose(const std::vector<Pose>& samples);

}  // namespace cellcal

namespace cellcal {

// A chessboard is symmetric under a half turn, so a detector may number its corners from either end. Relabels
// (id -> n-1-id) the chessboard views whose numbering disagrees with the consistent majority, judged by the
// reprojection under the initialisation. Returns how many views were relabelled (0 when the dataset cannot be
// initialised).
int HarmonizeChessboardOrder(Dataset* dataset);

}  // namespace cellcal
