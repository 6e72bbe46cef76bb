// Intrinsic calibration from image files (`cellcal intrinsics`, docs/intrinsics.md): the target found in
// every image or video frame (detect/), the images where it is not named, a board layout its markers
// contradict refused with the fix; then Zhang's start and the bundle adjustment refinement with covariance
// (solver/intrinsic_calibration.h), optionally once more without the images that stand out; the image
// coverage of the corners used; the OpenCV FileStorage file and the JSON summary. It reads images and finds
// targets in them: it lives in io/, which depends on detect/ (docs/architecture.md).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "problems/targets.h"
#include "solver/coverage.h"
#include "solver/intrinsic_calibration.h"

namespace cellcal {

struct CalibrationImages {
  size_t tried = 0;                    // images and frames searched
  std::vector<CalibrationView> views;  // where the target was found
  std::vector<std::string> failed;     // "PATH: why" where it was not
  int width_px = 0, height_px = 0;     // of every image with the target
};

// Throws InputError for an image of another size than the first, or (naming `flag`, that gave `spec`) a board
// whose markers fit the layout with its axes swapped far better than the declared one. Images are read and
// searched on `threads` threads (0: every core); on one, the result is the same every run.
CalibrationImages FindCalibrationViews(const std::vector<std::string>& images,
                                       const TargetGeometry& target,
                                       const std::string& flag,
                                       const std::string& spec,
                                       int threads = 1);

struct IntrinsicsCalibration {
  IntrinsicsResult result;
  std::vector<CalibrationView> views;  // those calibrated from
  std::vector<std::string> dropped;    // outlier images left out (drop_outliers)
  std::string kept_note;               // why outlier images were kept after all (too few left without them)
  ImageCoverage coverage;              // where the corners were: the distortion is known there only
};

// Calibrates from the views; with `drop_outliers`, again without the images whose RMS stands out (unless
// fewer than kMinViewsLeft, or fewer than half, would be left: then they are kept, saying why). Throws
// UnsolvableError naming `source` (where the images came from) and how many images were usable.
IntrinsicsCalibration CalibrateFromViews(const CalibrationImages& images,
                                         const TargetGeometry& target,
                                         const IntrinsicsOptions& options,
                                         bool drop_outliers,
                                         const std::string& source);

// The OpenCV FileStorage YAML of the calibration (read back by cell.yaml's intrinsics_file), written
// atomically.
void WriteIntrinsicsFile(const std::string& path,
                         const IntrinsicsCalibration& c,
                         int width_px,
                         int height_px);

// The --json summary: the intrinsics, their sigmas (both conventions), per-image RMS, outlier, failed and
// dropped images, coverage.
nlohmann::json IntrinsicsJson(const IntrinsicsCalibration& c, const CalibrationImages& images);

}  // namespace cellcal
