// The ball in every camera's images or video (`cellcal track`, docs/localisation.md): where each camera's
// images are (CAM=PATH,... or a folder with one folder or video per camera), the ball found in every frame in
// parallel (detect/ball.h), and the smoothed trajectory as CSV. It reads images and finds the ball in them:
// it lives in io/, which depends on detect/ (docs/architecture.md).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "detect/ball.h"
#include "solver/localise/track.h"

namespace cellcal {

// CAM=PATH,... (each a folder of images, a glob or a video) or a folder holding one folder or video per
// camera of the calibration, named by the camera: (camera index, path) of two cameras or more. Throws
// InputError naming `flag`, the flag that gave `images`.
std::vector<std::pair<int, std::string>> CameraSources(const std::string& images,
                                                       const Calibration& calibration,
                                                       const std::string& flag);

// Every frame of every source and the ball found in it, the frames read and searched `threads` at a time
// (0: every core). Throws InputError for a frame that cannot be read.
std::vector<BallSequence> FindBall(const std::vector<std::pair<int, std::string>>& sources,
                                   const BallDetectorOptions& detector,
                                   int threads,
                                   const std::string& flag);

// id,frame,time_s,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s and the position's covariance (docs/format.md §11.3).
std::string SmoothedCsvText(const std::vector<SmoothedPoint>& points);

}  // namespace cellcal
