// The one projection function against OpenCV's cv::projectPoints for every distortion model (0, 4, 5, 8, 12
// and 14 coefficients), its derivatives through Ceres jets against central differences, and the hand-written
// Jacobians of ProjectPointWithJacobians against those jets, out to the image's edges and corners.
#include "problems/camera_model.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

namespace cellcal {
namespace {

std::vector<double> Coefficients(int n) {
  const std::vector<double> all = {-0.28, 0.09,   0.0012,  -0.0007, -0.015, 0.02,  -0.01,
                                   0.004, 0.0015, -0.0008, 0.0011,  0.0006, 0.012, -0.009};
  return std::vector<double>(all.begin(), all.begin() + n);
}

class ProjectVsOpenCv : public ::testing::TestWithParam<int> {};

TEST_P(ProjectVsOpenCv, AgreesWithProjectPoints) {
  const int n = GetParam();
  CameraIntrinsics in;
  in.width_px = 1280, in.height_px = 960, in.fx_px = 1010.5, in.fy_px = 1003.25, in.cx_px = 641.3,
  in.cy_px = 479.1;
  in.distortion = Coefficients(n);
  std::mt19937 rng(n);
  std::uniform_real_distribution<double> xy(-0.45, 0.45), z(0.3, 3.0);
  std::vector<cv::Point3d> pts;
  for (int i = 0; i < 200; ++i) {
    const double zz = z(rng);
    pts.emplace_back(xy(rng) * zz, xy(rng) * zz, zz);
  }
  const cv::Matx33d k(in.fx_px, 0, in.cx_px, 0, in.fy_px, in.cy_px, 0, 0, 1);
  std::vector<cv::Point2d> uv_cv;
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, in.distortion, uv_cv);
  double max_err = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    Eigen::Vector2d uv;
    ASSERT_TRUE(Project(in, Eigen::Vector3d(pts[i].x, pts[i].y, pts[i].z), &uv));
    max_err = std::max(max_err, std::hypot(uv.x() - uv_cv[i].x, uv.y() - uv_cv[i].y));
  }
  EXPECT_LT(max_err, 1e-7) << n << " coefficients";
}

INSTANTIATE_TEST_SUITE_P(AllModels, ProjectVsOpenCv, ::testing::Values(0, 4, 5, 8, 12, 14));

TEST(Project, BehindTheCameraIsRefused) {
  CameraIntrinsics in;
  in.fx_px = in.fy_px = 500;
  Eigen::Vector2d uv;
  EXPECT_FALSE(Project(in, Eigen::Vector3d(0.1, 0.1, -1.0), &uv));
  EXPECT_FALSE(Project(in, Eigen::Vector3d(0.1, 0.1, 0.0), &uv));
}

TEST(Project, JetDerivativesMatchCentralDifferences) {
  using Jet = ceres::Jet<double, 3>;
  const std::vector<double> d = Coefficients(14);
  const double fc[4] = {900, 905, 320, 240};
  const double p[3] = {0.12, -0.08, 0.9};
  Jet fcj[4], dj[14], pj[3], uvj[2];
  for (int i = 0; i < 4; ++i) fcj[i] = Jet(fc[i]);
  for (int i = 0; i < 14; ++i) dj[i] = Jet(d[i]);
  for (int i = 0; i < 3; ++i) pj[i] = Jet(p[i], i);
  ASSERT_TRUE(ProjectPoint(fcj, dj, 14, pj, uvj));
  for (int i = 0; i < 3; ++i) {
    const double h = 1e-6;
    double pp[3] = {p[0], p[1], p[2]}, pm[3] = {p[0], p[1], p[2]};
    pp[i] += h, pm[i] -= h;
    double up[2], um[2];
    ProjectPoint(fc, d.data(), 14, pp, up);
    ProjectPoint(fc, d.data(), 14, pm, um);
    for (int r = 0; r < 2; ++r)
      EXPECT_NEAR(uvj[r].v[i], (up[r] - um[r]) / (2 * h), 1e-4 * std::max(1.0, std::abs(uvj[r].v[i])));
  }
}

// A strongly distorted camera (the rational model's barrel, thin prism and tilt) whose image edges are far
// from the pinhole's: where the hand-written derivatives have the most to get wrong.
CameraIntrinsics StronglyDistorted(int n) {
  CameraIntrinsics in;
  in.width_px = 640, in.height_px = 480, in.fx_px = 495.5, in.fy_px = 496.4, in.cx_px = 310.6,
  in.cy_px = 236.4;
  const std::vector<double> all = {-0.42, 0.17,  0.0027, 0.0002, 0.01,   0.02,  -0.03,
                                   0.015, 0.004, -0.002, 0.0035, 0.0017, 0.015, -0.02};
  in.distortion.assign(all.begin(), all.begin() + n);
  return in;
}

// Points whose pixels are on the image's edges and corners (through UnprojectPixel) and inside it, at
// several depths.
std::vector<Eigen::Vector3d> EdgeAndInnerPoints(const CameraIntrinsics& in) {
  const double w = in.width_px, h = in.height_px;
  const std::vector<Eigen::Vector2d> pixels = {{0.5, 0.5},         {w - 0.5, 0.5},    {0.5, h - 0.5},
                                               {w - 0.5, h - 0.5}, {w / 2, 0.5},      {w - 0.5, h / 2},
                                               {w / 2, h - 0.5},   {0.5, h / 2},      {w / 2, h / 2},
                                               {w * 0.3, h * 0.7}, {w * 0.8, h * 0.2}};
  std::vector<Eigen::Vector3d> points;
  for (const Eigen::Vector2d& uv : pixels) {
    const std::optional<Eigen::Vector2d> ray = UnprojectPixel(in, uv);
    EXPECT_TRUE(ray) << uv.transpose();
    if (!ray) continue;
    for (double z : {0.2, 1.0, 4.0}) points.emplace_back(ray->x() * z, ray->y() * z, z);
  }
  return points;
}

class ProjectionJacobians : public ::testing::TestWithParam<int> {};

TEST_P(ProjectionJacobians, EqualAutomaticDifferentiationOutToTheCorners) {
  const int n = GetParam();
  const CameraIntrinsics in = StronglyDistorted(n);
  // Jet coordinates: the point (0-2), then the intrinsics block (3-20).
  using Jet = ceres::Jet<double, 3 + kIntrinsicsBlockSize>;
  const Eigen::Vector4d fc = in.FocalAndCenter();
  Jet fcj[4], dj[14];
  for (int i = 0; i < 4; ++i) fcj[i] = Jet(fc[i], 3 + i);
  for (int i = 0; i < n; ++i) dj[i] = Jet(in.distortion[i], 7 + i);
  const std::vector<Eigen::Vector3d> points = EdgeAndInnerPoints(in);
  ASSERT_EQ(points.size(), 33u);
  for (const Eigen::Vector3d& p : points) {
    const Jet pj[3] = {Jet(p.x(), 0), Jet(p.y(), 1), Jet(p.z(), 2)};
    Jet uvj[2];
    ASSERT_TRUE(ProjectPoint(fcj, dj, n, pj, uvj));
    Eigen::Vector2d uv;
    Eigen::Matrix<double, 2, 3> d_point;
    Eigen::Matrix<double, 2, kIntrinsicsBlockSize> d_intrinsics;
    ASSERT_TRUE(
        ProjectPointWithJacobians(fc.data(), in.distortion.data(), n, p, &uv, &d_point, &d_intrinsics));
    for (int r = 0; r < 2; ++r) {
      EXPECT_NEAR(uv[r], uvj[r].a, 1e-9) << p.transpose();
      EXPECT_GT(uv[r], -1.0);
      EXPECT_LT(uv[r], (r == 0 ? in.width_px : in.height_px) + 1.0);
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(d_point(r, c), uvj[r].v[c], 1e-9 * std::max(1.0, std::abs(uvj[r].v[c])))
            << "d uv" << r << " / d point" << c << " at " << p.transpose();
      for (int c = 0; c < kIntrinsicsBlockSize; ++c)
        EXPECT_NEAR(d_intrinsics(r, c), uvj[r].v[3 + c], 1e-9 * std::max(1.0, std::abs(uvj[r].v[3 + c])))
            << "d uv" << r << " / d intrinsics" << c << " at " << p.transpose();
    }
    // The Jacobians are optional and change nothing of the projection.
    Eigen::Vector2d alone;
    ASSERT_TRUE(ProjectPointWithJacobians(fc.data(), in.distortion.data(), n, p, &alone, nullptr, nullptr));
    EXPECT_EQ(alone, uv);
  }
}

INSTANTIATE_TEST_SUITE_P(AllModels, ProjectionJacobians, ::testing::Values(0, 4, 5, 8, 12, 14));

TEST(ProjectionJacobians, BehindTheCameraIsRefused) {
  const CameraIntrinsics in = StronglyDistorted(5);
  const Eigen::Vector4d fc = in.FocalAndCenter();
  Eigen::Vector2d uv(7, 7);
  Eigen::Matrix<double, 2, 3> d_point;
  EXPECT_FALSE(ProjectPointWithJacobians(fc.data(), in.distortion.data(), 5, Eigen::Vector3d(0.1, 0.1, 0),
                                         &uv, &d_point, nullptr));
  EXPECT_FALSE(ProjectPointWithJacobians(fc.data(), in.distortion.data(), 5, Eigen::Vector3d(0.1, 0.1, -1),
                                         &uv, &d_point, nullptr));
  EXPECT_EQ(uv, Eigen::Vector2d(7, 7));
}

}  // namespace
}  // namespace cellcal
