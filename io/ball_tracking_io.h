// The ball_tracking scenario as files (docs/localisation.md): the dataset `cellcal simulate
// --scenario=ball_tracking` writes (the calibration, the ball's detections, the true cameras, the true
// trajectory and where each camera's frames see the ball, for `cellcal render`).
#pragma once

#include <cstdint>
#include <string>

#include "solver/localise/ball_tracking.h"

namespace cellcal {

// Writes the dataset into `dir` atomically (replacing only a ball_tracking dataset).
void WriteBallTrackingDataset(const std::string& dir, const BallTrackingSimulation& sim, uint64_t seed);

}  // namespace cellcal
