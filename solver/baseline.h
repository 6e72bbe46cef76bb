// The averaging baseline of Schmidt & Wang 2013, written as they describe it, for comparison with the joint
// bundle adjustment:
//  - global camera extrinsics from a closed-form eye-to-hand calibration on the tool target (OpenCV
//    calibrateHandEye, with the robot poses inverted), and the tool target's offset averaged from it;
//  - the arm camera's hand-eye from a closed-form calibrateHandEye on the same snapshots (camera_from_object
//  by PnP
//    of the object's markers with their CAD offsets);
//  - the global positioning module: per marker (or per image) PnP in the global cameras, the object pose
//  through
//    the marker's CAD offset, averaged over markers and images (the coarse pose);
//  - the local positioning module: the same in the arm camera at every snapshot, the camera pose from the
//  robot
//    pose and the hand-eye, averaged over markers and snapshots (the fine pose).
// Averages are mean translation and normalised quaternion average.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "problems/cell_problem.h"

namespace cellcal {

struct BaselineOptions {
  enum class Method { kPerMarker, kPerImage };
  Method method = Method::kPerMarker;
};

struct PoseSpread {
  int samples = 0;
  Eigen::Vector3d translation_std_mm = Eigen::Vector3d::Zero();  // per parent axis
  double rotation_rms_deg = 0;                                   // RMS angle of the samples from their mean
};

struct BaselineResult {
  FrameSet frames;  // camera/*, camera/ARM, target/TOOL, object/O@S (the fine pose)
  std::map<std::string, Pose> global_objects;  // object/O@S -> the coarse pose from the global cameras
  std::map<std::string, PoseSpread> spread;    // per frame (and "global:object/O@S")
  std::vector<std::string> notes;              // what could not be estimated, and why
};

// Throws UnsolvableError when the dataset lacks what the paper's pipeline needs (a robot, markers with CAD
// offsets on an object).
BaselineResult RunBaseline(const CellProblem& problem, const BaselineOptions& options);

}  // namespace cellcal
