// The summary of `cellcal solve --json` for scripts (docs/cli.md): the verdict, the solver's figures, the
// reprojection RMS per camera and per target, the noise groups (declared, estimated, used), what was
// dropped, the calibrated value and uncertainty of every static frame (and of refined intrinsics), the
// cross-validation and where the time went.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "solver/solve_cell.h"

namespace cellcal {

// The frames a calibration hands on: every frame that is not one snapshot's (cameras, hand-eye transforms,
// targets, objects), in the result's order.
std::vector<const Frame*> CalibratedFrames(const SolveResult& result);

// A calibrated frame as people read it: translation in mm and rotation vector in degrees (parent_from_frame),
// and the 1-sigma per axis of the parent frame (NaN without a covariance).
struct FrameReading {
  Eigen::Vector3d translation_mm, rotation_vector_deg, sigma_translation_mm, sigma_rotation_deg;
};
FrameReading ReadingOf(const Frame& frame);

// `dataset` and `result_file` as the command was given them.
nlohmann::json SolveSummaryJson(const CellSolution& solution,
                                const std::string& dataset,
                                const std::string& result_file);

}  // namespace cellcal
