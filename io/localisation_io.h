// The files of the localisation (docs/format.md §8): a calibration read from a result file of `cellcal
// solve` (camera frames, their covariance, intrinsics, pixel and robot noise), the 2-D detections of points
// (detections.csv), and the triangulated points written as CSV. Errors name the file, the line and the field.
#pragma once

#include <string>
#include <vector>

#include "solver/localise/triangulation.h"

namespace cellcal {

// Reads the cameras of a result file (or of a calibration written by `simulate --scenario=ball_tracking`):
// frames camera/NAME of kind camera (world_from_camera) or hand_eye (flange_from_camera) with their
// covariance, intrinsics.cameras.NAME, and noise.groups ("camera/NAME pixels", "robot rotation", "robot
// translation", their `used` values).
Calibration ReadCalibration(const std::string& path);

// The text of a calibration file in the result schema (kind: result), readable by ReadCalibration and
// ReadTruth.
std::string CalibrationYamlText(const Calibration& calibration,
                                const std::map<std::string, std::string>& provenance);

// detections.csv: header frame,time_s,camera,id,u_px,v_px, optionally followed by the measured
// world_from_flange (flange_tx_m,flange_ty_m,flange_tz_m,flange_qw,flange_qx,flange_qy,flange_qz), required
// on the rows of a camera on the flange. Every camera must be one of the calibration's.
std::vector<Detection> ReadDetections(const std::string& path, const Calibration& calibration);
std::string DetectionsCsvText(const Calibration& calibration, const std::vector<Detection>& detections);

// The header and rows of `cellcal triangulate --out`.
const std::vector<std::string>& PointsCsvHeader();
std::string PointsCsvText(const std::vector<LocalisedPoint>& points);

}  // namespace cellcal
