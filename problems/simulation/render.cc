// Implementation of the renderer (see render.h): inverse mapping. Every pixel's ray (undistorted once per
// camera) is intersected with each target's plane and the target's printed pattern is sampled there.
#include "problems/simulation/render.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <random>

namespace cellcal {
namespace {

// The printed pattern of a target: an image and the target-frame rectangle it covers (x0, y0 at pixel (0, 0);
// metres per pixel; whether target y grows with image rows).
struct Pattern {
  cv::Mat image;  // 8-bit
  double x0 = 0, y0 = 0, m_per_px = 0;
  bool y_down = true;
};

Pattern MakePattern(const TargetGeometry& g) {
  Pattern p;
  const int px_per_cell = 24;
  if (g.kind == TargetKind::kMarker) {
    auto dict = cv::aruco::getPredefinedDictionary(DictionaryIndex(g.dictionary));
    const int bits = dict->markerSize + 2, side = bits * px_per_cell, margin = px_per_cell * 2;
    cv::Mat m;
    cv::aruco::drawMarker(dict, g.marker_id, side, m, 1);
    p.image = cv::Mat(side + 2 * margin, side + 2 * margin, CV_8U, cv::Scalar(255));
    m.copyTo(p.image(cv::Rect(margin, margin, side, side)));
    p.m_per_px = g.marker_side_m / side;
    p.x0 = -g.marker_side_m / 2 - margin * p.m_per_px;
    p.y0 = g.marker_side_m / 2 + margin * p.m_per_px;  // y up: row 0 is the top
    p.y_down = false;
  } else if (g.kind == TargetKind::kArucoGrid || g.kind == TargetKind::kCharuco) {
    auto dict = cv::aruco::getPredefinedDictionary(DictionaryIndex(g.dictionary));
    const double ppm = 4000;  // pixels per metre of the pattern
    cv::Mat img;
    if (g.kind == TargetKind::kArucoGrid) {
      auto board = cv::aruco::GridBoard::create(g.cols, g.rows, static_cast<float>(g.marker_side_m),
                                                static_cast<float>(g.separation_m), dict, g.marker_id);
      const double w = g.cols * g.marker_side_m + (g.cols - 1) * g.separation_m,
                   h = g.rows * g.marker_side_m + (g.rows - 1) * g.separation_m;
      board->draw(cv::Size(static_cast<int>(w * ppm), static_cast<int>(h * ppm)), img, 0, 1);
      p.m_per_px = w / img.cols;
    } else {
      auto board = cv::aruco::CharucoBoard::create(g.cols, g.rows, static_cast<float>(g.square_m),
                                                   static_cast<float>(g.marker_side_m), dict);
      board->draw(
          cv::Size(static_cast<int>(g.cols * g.square_m * ppm), static_cast<int>(g.rows * g.square_m * ppm)),
          img, 0, 1);
      p.m_per_px = g.cols * g.square_m / img.cols;
    }
    const int margin = static_cast<int>(0.02 * ppm);
    p.image = cv::Mat(img.rows + 2 * margin, img.cols + 2 * margin, CV_8U, cv::Scalar(255));
    img.copyTo(p.image(cv::Rect(margin, margin, img.cols, img.rows)));
    p.x0 = p.y0 = -margin * p.m_per_px;
  } else if (g.kind == TargetKind::kChessboard) {
    const int sq = 40, nx = g.cols + 1, ny = g.rows + 1, margin = sq;
    p.image = cv::Mat(ny * sq + 2 * margin, nx * sq + 2 * margin, CV_8U, cv::Scalar(255));
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x)
        if ((x + y) % 2 == 0) p.image(cv::Rect(margin + x * sq, margin + y * sq, sq, sq)).setTo(0);
    p.m_per_px = g.square_m / sq;
    p.x0 = p.y0 = -g.square_m - margin * p.m_per_px;  // inner corner (0, 0) is one square in
  } else if (g.kind == TargetKind::kCircleGrid || g.kind == TargetKind::kAsymmetricCircleGrid) {
    // Black dots of half the spacing across on white, centres where TargetPoints puts them.
    const int px = 48, margin = px;  // pattern pixels per spacing
    const bool asym = g.kind == TargetKind::kAsymmetricCircleGrid;
    const int nx = asym ? 2 * g.cols : g.cols, ny = g.rows;
    p.image = cv::Mat(ny * px + 2 * margin, nx * px + 2 * margin, CV_8U, cv::Scalar(255));
    const int shift = 4;  // sub-pixel centres
    for (const TargetPoint& tp : g.Points()) {
      const int radius = (tp.id == 0 && g.origin_dot ? px * 3 / 8 : px / 4) << shift;
      const cv::Point centre(
          static_cast<int>(std::lround((margin + tp.position_m.x() / g.square_m * px) * (1 << shift))),
          static_cast<int>(std::lround((margin + tp.position_m.y() / g.square_m * px) * (1 << shift))));
      cv::circle(p.image, centre, radius, cv::Scalar(0), cv::FILLED, cv::LINE_AA, shift);
    }
    p.m_per_px = g.square_m / px;
    p.x0 = p.y0 = -margin * p.m_per_px;
  }
  return p;
}

double Sample(const Pattern& p, double x, double y, bool* inside) {
  // Pattern pixel c covers [x0 + c m, x0 + (c + 1) m]: its centre, where bilinear sampling puts it, is c +
  // 0.5.
  const double col = (x - p.x0) / p.m_per_px - 0.5,
               row = (p.y_down ? (y - p.y0) / p.m_per_px : (p.y0 - y) / p.m_per_px) - 0.5;
  *inside = col >= 0 && row >= 0 && col < p.image.cols - 1 && row < p.image.rows - 1;
  if (!*inside) return 0;
  const int c = static_cast<int>(col), r = static_cast<int>(row);
  const double fc = col - c, fr = row - r;
  const auto at = [&](int rr, int cc) { return static_cast<double>(p.image.at<unsigned char>(rr, cc)); };
  return (1 - fr) * ((1 - fc) * at(r, c) + fc * at(r, c + 1)) +
         fr * ((1 - fc) * at(r + 1, c) + fc * at(r + 1, c + 1));
}

}  // namespace

struct Renderer::Data {
  std::vector<std::vector<Eigen::Vector2d>> rays;  // per camera, per sub-pixel sample
  std::vector<std::optional<Pattern>> patterns;    // per target
};

Renderer::Renderer(const CellProblem& problem, std::vector<Pose> true_poses, const RenderOptions& options)
    : problem_(problem), truth_(std::move(true_poses)), options_(options), data_(std::make_unique<Data>()) {
  const int ss = std::max(1, options_.supersample);
  for (const Camera& cam : problem_.cell().cameras) {
    const CameraIntrinsics& in = cam.intrinsics;
    std::vector<cv::Point2f> samples;
    samples.reserve(static_cast<size_t>(in.width_px) * in.height_px * ss * ss);
    for (int v = 0; v < in.height_px; ++v)
      for (int u = 0; u < in.width_px; ++u)
        for (int a = 0; a < ss; ++a)
          for (int b = 0; b < ss; ++b)
            samples.emplace_back(u - 0.5f + (b + 0.5f) / ss, v - 0.5f + (a + 0.5f) / ss);
    std::vector<cv::Point2f> start;
    const cv::Matx33d kmat(in.fx_px, 0, in.cx_px, 0, in.fy_px, in.cy_px, 0, 0, 1);
    cv::undistortPoints(samples, start, kmat, in.distortion, cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 20, 1e-10));
    std::vector<Eigen::Vector2d> rays(samples.size());
    for (size_t i = 0; i < samples.size(); ++i)
      rays[i] = UnprojectPixel(in, Eigen::Vector2d(samples[i].x, samples[i].y),
                               Eigen::Vector2d(start[i].x, start[i].y))
                    .value_or(Eigen::Vector2d(start[i].x, start[i].y));
    data_->rays.push_back(std::move(rays));
  }
  for (const Target& t : problem_.cell().targets) {
    const TargetKind k = t.geometry.kind;
    const bool drawn = k == TargetKind::kMarker || k == TargetKind::kArucoGrid || k == TargetKind::kCharuco ||
                       k == TargetKind::kChessboard || k == TargetKind::kCircleGrid ||
                       k == TargetKind::kAsymmetricCircleGrid;
    data_->patterns.push_back(drawn ? std::optional<Pattern>(MakePattern(t.geometry)) : std::nullopt);
  }
}

Renderer::~Renderer() = default;

std::vector<unsigned char> Renderer::Render(int k, int c) const {
  const CellProblem& cp = problem_;
  const RenderOptions& opt = options_;
  const CameraIntrinsics& in = cp.cell().cameras[c].intrinsics;
  const int w = in.width_px, h = in.height_px, ss = std::max(1, opt.supersample);
  const std::vector<Eigen::Vector2d>& rays = data_->rays[c];
  std::vector<double> acc(rays.size(), 128.0);
  std::vector<double> depth(rays.size(), 1e300);
  const Pose world_from_camera = WorldFrom(cp.CameraChain(c, k), truth_);
  for (int t = 0; t < cp.num_targets(); ++t) {
    if (!data_->patterns[t] || !cp.TargetFrame(t)) continue;
    const Pattern& p = *data_->patterns[t];
    const Pose camera_from_target = world_from_camera.Inverse() * WorldFrom(cp.TargetChain(t, k), truth_);
    const Pose target_from_camera = camera_from_target.Inverse();
    // The pixels the pattern can cover: its outline projected, with a margin (all of them when part of it is
    // behind the camera or folded by the distortion).
    int u0 = 0, u1 = w - 1, v0 = 0, v1 = h - 1;
    {
      const double x_end = p.x0 + p.image.cols * p.m_per_px;
      const double y_end = p.y_down ? p.y0 + p.image.rows * p.m_per_px : p.y0 - p.image.rows * p.m_per_px;
      double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
      bool ok = true;
      for (int e = 0; e <= 8 && ok; ++e)
        for (int f = 0; f <= 8 && ok; ++f) {
          const Eigen::Vector3d q(p.x0 + (x_end - p.x0) * e / 8.0, p.y0 + (y_end - p.y0) * f / 8.0, 0.0);
          const Eigen::Vector3d pc = camera_from_target * q;
          Eigen::Vector2d uv;
          ok = pc.z() > 1e-6 && Project(in, pc, &uv) && std::abs(pc.x() / pc.z()) < 3 &&
               std::abs(pc.y() / pc.z()) < 3;
          if (ok)
            umin = std::min(umin, uv.x()), umax = std::max(umax, uv.x()), vmin = std::min(vmin, uv.y()),
            vmax = std::max(vmax, uv.y());
        }
      if (ok) {
        if (umax < -5 || vmax < -5 || umin > w + 5 || vmin > h + 5) continue;  // not in this image
        u0 = std::clamp(static_cast<int>(std::floor(umin)) - 4, 0, w - 1);
        u1 = std::clamp(static_cast<int>(std::ceil(umax)) + 4, 0, w - 1);
        v0 = std::clamp(static_cast<int>(std::floor(vmin)) - 4, 0, h - 1);
        v1 = std::clamp(static_cast<int>(std::ceil(vmax)) + 4, 0, h - 1);
      }
    }
    const Eigen::Vector3d o = target_from_camera.translation;
    const Eigen::Matrix3d r = target_from_camera.rotation.toRotationMatrix();
    for (int v = v0; v <= v1; ++v)
      for (int u = u0; u <= u1; ++u)
        for (int q = 0; q < ss * ss; ++q) {
          const size_t i = (static_cast<size_t>(v) * w + u) * ss * ss + q;
          const Eigen::Vector3d dir = r * Eigen::Vector3d(rays[i].x(), rays[i].y(), 1.0);
          if (std::abs(dir.z()) < 1e-12) continue;
          const double s = -o.z() / dir.z();  // ray parameter at the target plane (z = 0); camera z = s
          if (s <= 0 || s >= depth[i]) continue;
          bool inside = false;
          const Eigen::Vector3d hit = o + s * dir;
          const double value = Sample(p, hit.x(), hit.y(), &inside);
          if (inside) acc[i] = value, depth[i] = s;
        }
  }
  cv::Mat img(h, w, CV_64F);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      double sum = 0;
      const size_t base = (static_cast<size_t>(v) * w + u) * ss * ss;
      for (int q = 0; q < ss * ss; ++q) sum += acc[base + q];
      img.at<double>(v, u) = sum / (ss * ss);
    }
  if (opt.blur_px > 0) cv::GaussianBlur(img, img, cv::Size(0, 0), opt.blur_px);
  std::mt19937_64 rng(opt.seed * 1000003 + static_cast<uint64_t>(k) * 131 + static_cast<uint64_t>(c));
  std::normal_distribution<double> noise(0.0, opt.noise_gray);
  std::vector<unsigned char> out(static_cast<size_t>(w) * h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u)
      out[static_cast<size_t>(v) * w + u] =
          static_cast<unsigned char>(std::clamp(img.at<double>(v, u) + noise(rng), 0.0, 255.0) + 0.5);
  return out;
}

std::vector<unsigned char> RenderImage(
    const CellProblem& cp, const std::vector<Pose>& truth, int k, int c, const RenderOptions& opt) {
  return Renderer(cp, truth, opt).Render(k, c);
}

}  // namespace cellcal
