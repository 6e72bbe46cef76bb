// Implementation of the choice of calibration views (see view_choice.h).
#include "solver/view_choice.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <opencv2/calib3d.hpp>

#include "solver/coverage.h"

namespace cellcal {
namespace {

// A view's pose signature: the target plane's normal in the camera (x and y; z follows) and the log of its
// distance, under a camera of focal length the image's larger side at the image centre. One radian of tilt
// weighs as much as a factor e in distance.
struct Signature {
  bool valid = false;
  Eigen::Vector3d value = Eigen::Vector3d::Zero();
};

Signature PoseSignature(const CalibrationView& v,
                        const std::map<int, Eigen::Vector3d>& points,
                        int width_px,
                        int height_px) {
  Signature s;
  std::vector<cv::Point2d> plane, image;
  for (size_t i = 0; i < v.ids.size(); ++i) {
    const auto it = points.find(v.ids[i]);
    if (it == points.end()) continue;
    plane.emplace_back(it->second.x(), it->second.y());
    image.emplace_back(v.pixels[i].x(), v.pixels[i].y());
  }
  if (plane.size() < 4) return s;
  const cv::Mat H = cv::findHomography(plane, image, 0);
  if (H.empty()) return s;
  const double f = std::max(width_px, height_px);
  Eigen::Matrix3d K;
  K << f, 0, 0.5 * width_px, 0, f, 0.5 * height_px, 0, 0, 1;
  Eigen::Matrix3d h;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) h(r, c) = H.at<double>(r, c);
  const Eigen::Matrix3d m = K.inverse() * h;
  const double scale = m.col(0).norm();
  if (!(scale > 0) || !std::isfinite(scale)) return s;
  Eigen::Vector3d n = m.col(0).normalized().cross(m.col(1).normalized());
  if (n.z() < 0) n = -n;
  const Eigen::Vector3d t = m.col(2) / scale;  // the target origin in the camera, in target units
  if (!(t.norm() > 0)) return s;
  s.valid = true;
  s.value = Eigen::Vector3d(n.x(), n.y(), std::log(t.norm()));
  return s;
}

std::vector<char> Cells(const CalibrationView& v, int width_px, int height_px) {
  std::vector<char> seen(kCoverageCellsX * kCoverageCellsY, 0);
  for (const Eigen::Vector2d& p : v.pixels)
    if (const int cell = CoverageCell(p, width_px, height_px); cell >= 0) seen[cell] = 1;
  return seen;
}

}  // namespace

std::vector<int> ChooseViews(const std::vector<CalibrationView>& views,
                             const TargetGeometry& target,
                             int width_px,
                             int height_px,
                             int count) {
  const int n = static_cast<int>(views.size());
  std::vector<int> chosen;
  if (n <= count) {
    for (int i = 0; i < n; ++i) chosen.push_back(i);
    return chosen;
  }
  std::map<int, Eigen::Vector3d> points;
  for (const TargetPoint& p : target.Points()) points[p.id] = p.position_m;
  std::vector<Signature> signature(n);
  std::vector<std::vector<char>> cells(n);
  for (int i = 0; i < n; ++i) {
    signature[i] = PoseSignature(views[i], points, width_px, height_px);
    cells[i] = Cells(views[i], width_px, height_px);
  }
  std::vector<char> taken(n, 0), covered(cells[0].size(), 0);
  std::vector<double> nearest(n, std::numeric_limits<double>::infinity());  // to the chosen ones
  int first = 0;
  for (int i = 1; i < n; ++i)
    if (views[i].pixels.size() > views[first].pixels.size()) first = i;
  for (int next = first; static_cast<int>(chosen.size()) < count;) {
    chosen.push_back(next);
    taken[next] = 1;
    for (size_t c = 0; c < covered.size(); ++c) covered[c] = covered[c] || cells[next][c];
    for (int i = 0; i < n; ++i)
      if (signature[i].valid && signature[next].valid)
        nearest[i] = std::min(nearest[i], (signature[i].value - signature[next].value).norm());
    // The next: the most new cells (each worth a tenth of a radian of pose), then the farthest pose; a view
    // without a signature only for its cells.
    next = -1;
    double best = -1;
    for (int i = 0; i < n; ++i) {
      if (taken[i]) continue;
      int fresh = 0;
      for (size_t c = 0; c < covered.size(); ++c) fresh += cells[i][c] && !covered[c];
      const double spread = signature[i].valid && std::isfinite(nearest[i]) ? nearest[i] : 0.0;
      const double score = 0.1 * fresh + spread + (signature[i].valid ? 1e-9 : 0.0);
      if (score > best) best = score, next = i;
    }
    if (next < 0) break;
  }
  return chosen;
}

}  // namespace cellcal
