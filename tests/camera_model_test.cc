// The one projection function against OpenCV's cv::projectPoints for every distortion model (0, 4, 5, 8, 12
// and 14 coefficients), and its derivatives through Ceres jets against central differences.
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

}  // namespace
}  // namespace cellcal
