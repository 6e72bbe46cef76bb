// Smoothing of a triangulated trajectory (docs/localisation.md): a constant-velocity Kalman filter with white
// acceleration noise, forward, then the Rauch-Tung-Striebel smoother backward, per point id. The measurement
// noise of a frame is the pixel part of its point's covariance; the cameras' part is common to neighbouring
// frames (the same calibration error moves them all), so smoothing cannot reduce it and it is added back to
// the smoothed covariance unchanged.
#pragma once

#include <vector>

#include "solver/localise/triangulation.h"

namespace cellcal {

struct SmoothedPoint {
  std::string id;
  long frame = 0;
  double time_s = 0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero(), velocity_m_s = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance_m2 = Eigen::Matrix3d::Zero();  // of the position: smoothed pixels + cameras
};

struct SmootherOptions {
  double acceleration_sigma_m_s2 = 10.0;  // white acceleration noise, 1-sigma per axis (gravity is 9.81)
};

// The points of status kPoint, by id in order of time; frames of equal time are refused (InputError).
std::vector<SmoothedPoint> SmoothTrajectory(const std::vector<LocalisedPoint>& points,
                                            const SmootherOptions& options);

}  // namespace cellcal
