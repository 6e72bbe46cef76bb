// How much of each camera's image its observed points cover: the fraction of a grid of image cells that saw
// a point, and the range of radii from the principal point that they reach. Lens distortion is known only
// where points were seen; beyond the largest radius it is extrapolated. For the verdict of `solve` when it
// refines intrinsics, and for `cellcal intrinsics`.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "problems/camera_model.h"
#include "problems/cell_problem.h"

namespace cellcal {

// The grid and the thresholds, written once (docs/intrinsics.md).
constexpr int kCoverageCellsX = 8, kCoverageCellsY = 5;  // 40 cells
constexpr double kCoverageCellsCaution = 0.5;            // fraction of cells seen
constexpr double kCoverageRadiusCaution = 0.7;           // largest radius reached, 1 = the image corners

struct ImageCoverage {
  int cells = kCoverageCellsX * kCoverageCellsY;
  int cells_seen = 0;
  bool corners_seen[4] = {false, false, false, false};  // the image's four corner cells
  // Radii from the principal point, as a fraction of its distance to the farthest image corner.
  double min_radius = 0, max_radius = 0;
  long points = 0;
  bool Poor() const;
  // "corners in 6 of 40 cells, none near the corners of the image; distortion beyond r = 0.40 is
  // extrapolated" (empty when the coverage is good).
  std::string Describe() const;
};

ImageCoverage MeasureCoverage(const std::vector<Eigen::Vector2d>& pixels, const CameraIntrinsics& intrinsics);

// The grid cell (row-major, kCoverageCellsX per row) a pixel falls in; -1 outside the image.
int CoverageCell(const Eigen::Vector2d& pixel, int width_px, int height_px);

// Per camera, over its observations not marked in `dropped` (may be empty).
std::vector<ImageCoverage> MeasureCoverage(const CellProblem& problem,
                                           const std::vector<CameraIntrinsics>& intrinsics,
                                           const std::vector<char>& dropped);

}  // namespace cellcal
