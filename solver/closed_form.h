// Closed-form building blocks shared by the initialisation and the averaging baseline: PnP with OpenCV (IPPE
// for planar point sets, keeping the planar flip while it is plausible; SQPnP otherwise; refined by LM) and
// OpenCV's closed-form hand-eye.
#pragma once

#include <utility>
#include <vector>

#include "problems/camera_model.h"
#include "problems/geometry.h"

namespace cellcal {

// camera_from_points solutions with their RMS reprojection error (px), best first; empty when PnP fails.
std::vector<std::pair<Pose, double>> SolvePnp(const CameraIntrinsics& intrinsics,
                                              const std::vector<Eigen::Vector3d>& points,
                                              const std::vector<Eigen::Vector2d>& pixels);

// base_from_gripper[i] * X * camera_from_target[i] = const, by OpenCV's calibrateHandEye (Park, Daniilidis,
// Horaud, Tsai; the most self-consistent wins). False when none gives a finite answer.
bool ClosedFormHandEye(const std::vector<Pose>& base_from_gripper,
                       const std::vector<Pose>& camera_from_target,
                       Pose* x);

// Mean translation and normalised quaternion average (signs aligned to the first), as the baseline averages.
Pose MeanPose(const std::vector<Pose>& samples);

}  // namespace cellcal
