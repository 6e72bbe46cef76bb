// Implementation of the image coverage (see coverage.h).
#include "solver/coverage.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace cellcal {

bool ImageCoverage::Poor() const {
  return points > 0 && (cells_seen < kCoverageCellsCaution * cells || max_radius < kCoverageRadiusCaution);
}

std::string ImageCoverage::Describe() const {
  if (!Poor()) return "";
  const int corners = corners_seen[0] + corners_seen[1] + corners_seen[2] + corners_seen[3];
  char buf[256];
  std::snprintf(buf, sizeof(buf), "corners in %d of %d cells, %s; distortion beyond r = %.2f is extrapolated",
                cells_seen, cells,
                corners == 0   ? "none near the corners of the image"
                : corners == 4 ? "all four image corners reached"
                               : (std::to_string(corners) + " of the 4 image corners reached").c_str(),
                max_radius);
  return buf;
}

int CoverageCell(const Eigen::Vector2d& p, int width_px, int height_px) {
  if (!p.allFinite() || p.x() < 0 || p.y() < 0 || p.x() >= width_px || p.y() >= height_px) return -1;
  const int x = std::min(kCoverageCellsX - 1, static_cast<int>(p.x() * kCoverageCellsX / width_px));
  const int y = std::min(kCoverageCellsY - 1, static_cast<int>(p.y() * kCoverageCellsY / height_px));
  return y * kCoverageCellsX + x;
}

ImageCoverage MeasureCoverage(const std::vector<Eigen::Vector2d>& pixels, const CameraIntrinsics& in) {
  ImageCoverage c;
  if (in.width_px <= 0 || in.height_px <= 0) return c;
  std::vector<char> seen(c.cells, 0);
  const Eigen::Vector2d centre(in.cx_px, in.cy_px);
  double farthest = 0;
  for (const Eigen::Vector2d& corner :
       {Eigen::Vector2d(0, 0), Eigen::Vector2d(in.width_px, 0), Eigen::Vector2d(0, in.height_px),
        Eigen::Vector2d(in.width_px, in.height_px)})
    farthest = std::max(farthest, (corner - centre).norm());
  c.min_radius = pixels.empty() ? 0.0 : 1e300;
  for (const Eigen::Vector2d& p : pixels) {
    const int cell = CoverageCell(p, in.width_px, in.height_px);
    if (cell < 0) continue;
    seen[cell] = 1;
    const double r = (p - centre).norm() / farthest;
    c.min_radius = std::min(c.min_radius, r), c.max_radius = std::max(c.max_radius, r);
    ++c.points;
  }
  if (c.points == 0) c.min_radius = 0;
  c.cells_seen = static_cast<int>(std::count(seen.begin(), seen.end(), 1));
  c.corners_seen[0] = seen[0], c.corners_seen[1] = seen[kCoverageCellsX - 1];
  c.corners_seen[2] = seen[(kCoverageCellsY - 1) * kCoverageCellsX];
  c.corners_seen[3] = seen[kCoverageCellsY * kCoverageCellsX - 1];
  return c;
}

std::vector<ImageCoverage> MeasureCoverage(const CellProblem& problem,
                                           const std::vector<CameraIntrinsics>& intrinsics,
                                           const std::vector<char>& dropped) {
  std::vector<std::vector<Eigen::Vector2d>> pixels(problem.num_cameras());
  for (int i = 0; i < problem.num_observations(); ++i) {
    if (!dropped.empty() && dropped[i]) continue;
    const Observation& o = problem.observations()[i];
    pixels[o.camera].emplace_back(o.u_px, o.v_px);
  }
  std::vector<ImageCoverage> out;
  for (int c = 0; c < problem.num_cameras(); ++c) out.push_back(MeasureCoverage(pixels[c], intrinsics[c]));
  return out;
}

}  // namespace cellcal
