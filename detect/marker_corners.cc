// Implementation of the edge-based marker corner refinement (see marker_corners.h).
#include "detect/marker_corners.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <optional>

namespace cellcal {
namespace {

// Bilinear grey value at (x, y); nullopt outside the image.
std::optional<double> Sample(const cv::Mat& image, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= image.cols || y0 + 1 >= image.rows) return std::nullopt;
  const double fx = x - x0, fy = y - y0;
  auto at = [&](int r, int c) { return static_cast<double>(image.at<unsigned char>(r, c)); };
  return (1 - fy) * ((1 - fx) * at(y0, x0) + fx * at(y0, x0 + 1)) +
         fy * ((1 - fx) * at(y0 + 1, x0) + fx * at(y0 + 1, x0 + 1));
}

// A line n . p = d (n unit), fitted by total least squares.
struct Line {
  Eigen::Vector2d n;
  double d = 0;
};

std::optional<Line> FitLine(const std::vector<Eigen::Vector2d>& points) {
  if (points.size() < 3) return std::nullopt;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const auto& p : points) scatter += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(scatter);
  Line l;
  l.n = es.eigenvectors().col(0);  // the normal: direction of least spread
  l.d = l.n.dot(mean);
  return l;
}

// The edge of one side: at each base point, the sub-pixel edge along the side's normal, mapped by
// `to_line_space` (undistortion, or none), and a line through them.
template <typename Map>
std::optional<Line> SideEdge(const cv::Mat& image,
                             const std::vector<Eigen::Vector2d>& bases,
                             const Eigen::Vector2d& normal,
                             double reach,
                             const Map& to_line_space) {
  const double step = 0.2;
  const int half = static_cast<int>(std::ceil(reach / step));
  std::vector<Eigen::Vector2d> edge;
  for (const Eigen::Vector2d& base : bases) {
    std::vector<double> profile;
    bool inside = true;
    for (int k = -half - 1; k <= half + 1 && inside; ++k) {
      const auto v = Sample(image, base.x() + k * step * normal.x(), base.y() + k * step * normal.y());
      inside = v.has_value();
      if (inside) profile.push_back(*v);
    }
    if (!inside) continue;
    // The strongest gradient (either polarity), refined by a parabola through its neighbours.
    int best = -1;
    double best_g = 0;
    std::vector<double> g(profile.size(), 0.0);
    for (size_t k = 1; k + 1 < profile.size(); ++k) {
      g[k] = std::abs(profile[k + 1] - profile[k - 1]);
      if (g[k] > best_g) best_g = g[k], best = static_cast<int>(k);
    }
    if (best <= 1 || best >= static_cast<int>(profile.size()) - 2 || best_g < 4.0) continue;
    const double denom = g[best - 1] - 2 * g[best] + g[best + 1];
    const double offset = denom < 0 ? 0.5 * (g[best - 1] - g[best + 1]) / denom : 0.0;
    const double tau = (best - half - 1 + offset) * step;
    if (const auto mapped = to_line_space(base + tau * normal)) edge.push_back(*mapped);
  }
  if (edge.size() < std::max<size_t>(2, bases.size() / 2)) return std::nullopt;
  return FitLine(edge);
}

// Where to look for side i's edge (corners i to i + 1): evenly spread, away from the corners, where the other
// side's edge would pull.
std::vector<Eigen::Vector2d> SideSamples(const Eigen::Vector2d c[4], int i) {
  const Eigen::Vector2d a = c[i], b = c[(i + 1) % 4];
  const int samples = std::clamp(static_cast<int>((b - a).norm() / 1.5), 3, 24);
  std::vector<Eigen::Vector2d> out;
  for (int s = 0; s < samples; ++s) out.push_back(a + (0.2 + 0.6 * (s + 0.5) / samples) * (b - a));
  return out;
}

}  // namespace

void RefineMarkerCornersByEdges(const cv::Mat& image,
                                int cells,
                                const CameraIntrinsics* intrinsics,
                                std::vector<cv::Point2f>* corners) {
  if (corners->size() != 4) return;
  Eigen::Vector2d c[4];
  for (int i = 0; i < 4; ++i) c[i] = Eigen::Vector2d((*corners)[i].x, (*corners)[i].y);
  const double side =
      0.25 * ((c[0] - c[1]).norm() + (c[1] - c[2]).norm() + (c[2] - c[3]).norm() + (c[3] - c[0]).norm());
  // Half a bit cell each way: the border cell inside, the quiet margin outside, no other edge.
  const double reach = std::clamp(0.5 * side / cells, 0.6, 3.0);
  const bool distorted = intrinsics && !intrinsics->distortion.empty();
  auto to_line_space = [&](const Eigen::Vector2d& p) -> std::optional<Eigen::Vector2d> {
    return distorted ? UnprojectPixel(*intrinsics, p) : std::optional<Eigen::Vector2d>(p);
  };
  std::optional<Line> lines[4];
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d along = c[(i + 1) % 4] - c[i];
    if (along.norm() < 4.0) continue;
    const Eigen::Vector2d normal = Eigen::Vector2d(-along.y(), along.x()).normalized();
    lines[i] = SideEdge(image, SideSamples(c, i), normal, reach, to_line_space);
  }
  for (int i = 0; i < 4; ++i) {
    // Corner i is where side i-1 (from corner i-1 to i) meets side i.
    const auto& l1 = lines[(i + 3) % 4];
    const auto& l2 = lines[i];
    if (!l1 || !l2) continue;
    Eigen::Matrix2d m;
    m << l1->n.transpose(), l2->n.transpose();
    if (std::abs(m.determinant()) < 0.2) continue;  // nearly parallel sides: a degenerate view
    Eigen::Vector2d p = m.inverse() * Eigen::Vector2d(l1->d, l2->d);
    if (distorted && !Project(*intrinsics, Eigen::Vector3d(p.x(), p.y(), 1.0), &p)) continue;
    if ((p - c[i]).norm() > 0.5 * reach + 1.5) continue;  // far from where it was: keep the original
    (*corners)[i] = cv::Point2f(static_cast<float>(p.x()), static_cast<float>(p.y()));
  }
}

}  // namespace cellcal
