// Automatic initialisation: a first value for every frame of a CellProblem, from no initial guess. Per image
// and target group, PnP (IPPE for planar targets, both solutions kept); closed-form hand-eye (OpenCV
// calibrateHandEye under RANSAC) for an arm camera looking at a static scene and for a fixed camera looking
// at a target on the flange; then propagation outward from what is known (world, the robot's flange poses,
// fixed cameras, CAD offsets), each frame a robust average (rotation medoid, inliers averaged) of its
// measurements. Values given in the dataset are used when present. Frames that nothing determines are
// reported by name, with the reason.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "problems/cell_problem.h"
#include "solver/closed_form.h"

namespace cellcal {

// The PnP of one image's group of targets (see MeasureImages).
struct PnpMeasurement {
  int snapshot = 0;  // index
  int camera = 0;
  MountChain camera_chain;
  FrameId group_mount;                  // world, a flange, an object in a session, a board at a snapshot
  std::optional<FrameId> group_target;  // a single target of unknown offset; none for a mount group
  std::vector<Pose> camera_from_group;  // PnP solutions, best first
  // A few of the group's points (in the group's frame) and their pixels, spread over the group: a pose that
  // other views suggest is checked against the pixels of this one.
  std::vector<Eigen::Vector3d> check_points;
  std::vector<Eigen::Vector2d> check_pixels;
};

struct Initialization {
  std::vector<std::optional<Pose>> poses;    // per frame of the problem; empty where nothing determines it
  std::vector<std::string> undetermined;     // the frames nothing determines, each with the reason
  std::string log;                           // how each frame was found
  std::vector<PnpMeasurement> measurements;  // the images' PnP it started from (MeasureImages)
  // Every frame's value; CHECKs that none is undetermined.
  std::vector<Pose> Poses() const;
};

// `dropped` (per observation, may be empty) marks observations to leave out.
Initialization Initialize(const CellProblem& problem,
                          const std::vector<char>& dropped = {},
                          const InitOptions& options = InitOptions());

// The two halves of Initialize, for callers that try several robot poses on the same images (the convention
// checks): the PnP of every image, which does not depend on the robot; then the propagation from `given`
// (per frame of the problem: the known value, or nullopt).
std::vector<PnpMeasurement> MeasureImages(const CellProblem& problem,
                                          const std::vector<char>& dropped,
                                          const InitOptions& options);
Initialization InitializeFrom(const CellProblem& problem,
                              const std::vector<PnpMeasurement>& measurements,
                              std::vector<std::optional<Pose>> given,
                              const InitOptions& options);

}  // namespace cellcal
