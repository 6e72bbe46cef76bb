// Intrinsic calibration (solver/intrinsic_calibration.h): the published OpenCV sample calibration reproduced
// from its own images (read in place from ../shared when present), equality with OpenCV's calibrateCamera on
// the same detections, the ChArUco reference, the reported 1-sigma checked by Monte Carlo on synthetic views,
// a view that stands out named, and clear refusals of bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <random>

#include "detect/detection.h"
#include "io/target_spec.h"
#include "problems/errors.h"
#include "solver/intrinsic_calibration.h"
#include "test_util.h"

namespace cellcal {
namespace {

const std::string kReal = std::string(CELLCAL_SHARED_DIR) + "/datasets/real";

std::vector<CalibrationView> Detect(const std::string& glob, const TargetGeometry& target, int* w, int* h) {
  std::vector<CalibrationView> views;
  for (const std::string& path : ListImages(glob, "--images")) {
    std::string why;
    ImageDetections d;
    if (!DetectInImageFile(path, {target}, &d, &why) || d.targets.empty()) continue;
    *w = d.width_px, *h = d.height_px;
    views.push_back({path, d.targets[0].ids, d.targets[0].pixels_px});
  }
  return views;
}

TEST(RealChessboard, ReproducesThePublishedCalibrationAndOpenCv) {
  if (!std::filesystem::exists(kReal + "/opencv_chessboard"))
    GTEST_SKIP() << "shared real data not found at " << kReal;
  const TargetGeometry board = ParseTargetSpec("chessboard:9x6:0.025", "--target");
  int w = 0, h = 0;
  const auto views = Detect(kReal + "/opencv_chessboard/left*.jpg", board, &w, &h);
  ASSERT_EQ(views.size(), 13u);
  IntrinsicsOptions opt;
  opt.fix_aspect_ratio = true;
  const IntrinsicsResult r = CalibrateIntrinsics(views, board, w, h, opt);
  // The reference published with the images (left_intrinsics.yml, OpenCV's sample).
  EXPECT_NEAR(r.intrinsics.fx_px, 535.91573, 0.5);
  EXPECT_NEAR(r.intrinsics.fy_px, 535.91573, 0.5);
  EXPECT_NEAR(r.intrinsics.cx_px, 342.28315, 0.5);
  EXPECT_NEAR(r.intrinsics.cy_px, 235.57083, 0.5);
  // OpenCV's calibrateCamera on the same detections.
  std::vector<std::vector<cv::Point3f>> op;
  std::vector<std::vector<cv::Point2f>> ip;
  const auto pts = board.Points();
  for (const auto& v : views) {
    std::vector<cv::Point3f> o;
    std::vector<cv::Point2f> i;
    for (size_t k = 0; k < v.ids.size(); ++k) {
      o.emplace_back(pts[v.ids[k]].position_m.x(), pts[v.ids[k]].position_m.y(), 0.f);
      i.emplace_back(v.pixels[k].x(), v.pixels[k].y());
    }
    op.push_back(o), ip.push_back(i);
  }
  cv::Mat k = cv::Mat::eye(3, 3, CV_64F), d, std_in, std_ex, per_view;
  std::vector<cv::Mat> rv, tv;
  cv::calibrateCamera(op, ip, cv::Size(w, h), k, d, rv, tv, std_in, std_ex, per_view,
                      cv::CALIB_FIX_ASPECT_RATIO);
  EXPECT_NEAR(r.intrinsics.fx_px, k.at<double>(0, 0), 0.05);
  EXPECT_NEAR(r.intrinsics.fy_px, k.at<double>(1, 1), 0.05);
  EXPECT_NEAR(r.intrinsics.cx_px, k.at<double>(0, 2), 0.05);
  EXPECT_NEAR(r.intrinsics.cy_px, k.at<double>(1, 2), 0.05);
  // OpenCV 4.6 divides the squared errors of both image axes by the number of points, not of residuals, so
  // its standard deviations are sqrt(2) too large (the Monte Carlo test below shows ours are right). With the
  // aspect ratio fixed it reports fx's deviation as 0 and fy's for both.
  const double s_fy = std_in.at<double>(1), s_cx = std_in.at<double>(2), s_cy = std_in.at<double>(3);
  EXPECT_NEAR(r.Sigma("fx") / (s_fy / std::sqrt(2.0)), 1.0, 0.2);
  EXPECT_NEAR(r.Sigma("fy") / (s_fy / std::sqrt(2.0)), 1.0, 0.2);
  EXPECT_NEAR(r.Sigma("cx") / (s_cx / std::sqrt(2.0)), 1.0, 0.2);
  EXPECT_NEAR(r.Sigma("cy") / (s_cy / std::sqrt(2.0)), 1.0, 0.2);
  // And in OpenCV's own convention, reported alongside: within 20 % of what calibrateCamera prints.
  for (size_t i = 0; i < r.names.size(); ++i) {
    const int opencv_index = r.names[i] == "fx"   ? 1
                             : r.names[i] == "fy" ? 1
                             : r.names[i] == "cx" ? 2
                             : r.names[i] == "cy" ? 3
                                                  : -1;
    if (opencv_index < 0) continue;
    EXPECT_NEAR(r.sigma_opencv_convention[i] / std_in.at<double>(opencv_index), 1.0, 0.2) << r.names[i];
  }
  EXPECT_EQ(r.per_image_rms_px.size(), 13u);
}

TEST(SyntheticViews, AViewThatStandsOutIsNamed) {
  CameraIntrinsics truth;
  truth.width_px = 1280, truth.height_px = 960, truth.fx_px = 1000, truth.fy_px = 1000, truth.cx_px = 640,
  truth.cy_px = 480;
  truth.distortion = {-0.1, 0.02, 0, 0, 0};
  const TargetGeometry board = ParseTargetSpec("chessboard:9x6:0.03", "--target");
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.2);
  std::uniform_real_distribution<double> pu(-1, 1);
  std::vector<CalibrationView> views;
  for (int v = 0; v < 10; ++v) {
    const Pose camera_from_board(
        QuaternionFromEuler("XYZ", EulerFrame::kIntrinsic, {0.5 * pu(rng), 0.5 * pu(rng), 0.3 * pu(rng)}),
        Eigen::Vector3d(-0.12 + 0.1 * pu(rng), -0.075 + 0.08 * pu(rng), 0.7 + 0.2 * pu(rng)));
    CalibrationView view{"view" + std::to_string(v), {}, {}};
    for (const auto& p : board.Points()) {
      Eigen::Vector2d uv;
      ASSERT_TRUE(Project(truth, camera_from_board * p.position_m, &uv));
      view.ids.push_back(p.id);
      view.pixels.push_back(uv + Eigen::Vector2d(noise(rng), noise(rng)) *
                                     (v == 7 ? 8.0 : 1.0));  // view 7: blurred
    }
    views.push_back(view);
  }
  const IntrinsicsResult r =
      CalibrateIntrinsics(views, board, truth.width_px, truth.height_px, IntrinsicsOptions());
  EXPECT_EQ(r.outlier_images, std::vector<std::string>{"view7"});
}

TEST(RealCharuco, MatchesItsReference) {
  if (!std::filesystem::exists(kReal + "/opencv_charuco"))
    GTEST_SKIP() << "shared real data not found at " << kReal;
  const TargetGeometry board = ParseTargetSpec("charuco:5x7:0.04:0.02:DICT_6X6_250", "--target");
  int w = 0, h = 0;
  const auto views = Detect(kReal + "/opencv_charuco/img_0*.jpg", board, &w, &h);
  ASSERT_EQ(views.size(), 4u);
  const IntrinsicsResult r = CalibrateIntrinsics(views, board, w, h, IntrinsicsOptions());
  // Four views determine the focal length to about 3 %: agreement within 2 of our own sigmas, and within 2 %.
  const double reference[4] = {452.5107, 456.7671, 317.7030, 277.7516};
  const double value[4] = {r.intrinsics.fx_px, r.intrinsics.fy_px, r.intrinsics.cx_px, r.intrinsics.cy_px};
  const char* names[4] = {"fx", "fy", "cx", "cy"};
  for (int i = 0; i < 4; ++i) {
    EXPECT_LT(std::abs(value[i] - reference[i]), 2 * r.Sigma(names[i])) << names[i];
    EXPECT_LT(std::abs(value[i] - reference[i]), 0.02 * reference[i]) << names[i];
  }
  EXPECT_GT(r.Sigma("fx"), 5.0);  // and the sigma says how weak four views are
}

// Synthetic views with known noise: the reported 1-sigma matches the spread of the estimates.
TEST(SyntheticViews, ReportedSigmaMatchesMonteCarlo) {
  CameraIntrinsics truth;
  truth.width_px = 1280, truth.height_px = 960, truth.fx_px = 1100, truth.fy_px = 1098, truth.cx_px = 645,
  truth.cy_px = 478;
  truth.distortion = {-0.12, 0.05, 0.0005, -0.0003, 0.0};
  const TargetGeometry board = ParseTargetSpec("chessboard:9x6:0.03", "--target");
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0, 0.3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> fx, cx;
  double sigma_fx = 0, sigma_cx = 0;
  const int trials = 60;
  for (int t = 0; t < trials; ++t) {
    std::mt19937 pose_rng(5);  // the same 12 board poses every trial, new noise
    std::uniform_real_distribution<double> pu(-1, 1);
    std::vector<CalibrationView> views;
    for (int v = 0; v < 12; ++v) {
      const Pose camera_from_board(
          QuaternionFromEuler("XYZ", EulerFrame::kIntrinsic,
                              {0.5 * pu(pose_rng), 0.5 * pu(pose_rng), 0.3 * pu(pose_rng)}),
          Eigen::Vector3d(-0.12 + 0.1 * pu(pose_rng), -0.075 + 0.08 * pu(pose_rng),
                          0.7 + 0.2 * pu(pose_rng)));
      CalibrationView view{"view" + std::to_string(v), {}, {}};
      for (const auto& p : board.Points()) {
        Eigen::Vector2d uv;
        ASSERT_TRUE(Project(truth, camera_from_board * p.position_m, &uv));
        view.ids.push_back(p.id);
        view.pixels.push_back(uv + Eigen::Vector2d(noise(rng), noise(rng)));
      }
      views.push_back(view);
    }
    const IntrinsicsResult r =
        CalibrateIntrinsics(views, board, truth.width_px, truth.height_px, IntrinsicsOptions());
    fx.push_back(r.intrinsics.fx_px), cx.push_back(r.intrinsics.cx_px);
    sigma_fx += r.Sigma("fx") / trials, sigma_cx += r.Sigma("cx") / trials;
  }
  auto std_of = [](const std::vector<double>& v, double truth_value) {
    double s = 0;
    for (double x : v) s += (x - truth_value) * (x - truth_value);
    return std::sqrt(s / v.size());
  };
  // 60 trials estimate a spread to about 9 %.
  EXPECT_NEAR(std_of(fx, truth.fx_px) / sigma_fx, 1.0, 0.25);
  EXPECT_NEAR(std_of(cx, truth.cx_px) / sigma_cx, 1.0, 0.25);
}

TEST(BadInput, IsRefusedWithTheReason) {
  test::TempDir tmp;
  EXPECT_THROW(ListImages(tmp.path(), "--images"), InputError);  // an empty folder
  EXPECT_THROW(ParseTargetSpec("chessboard:9by6:0.025", "--target"), InputError);
  EXPECT_THROW(ParseTargetSpec("charuco:5x7:0.04:0.05:DICT_6X6_250", "--target"),
               InputError);  // marker larger than square
  EXPECT_THROW(ParseTargetSpec("hexboard:3x3:1", "--target"), InputError);
  test::WriteFile(tmp / "broken.png", "this is not a PNG");
  std::string why;
  ImageDetections d;
  EXPECT_FALSE(
      DetectInImageFile(tmp / "broken.png", {ParseTargetSpec("chessboard:9x6:0.025", "--target")}, &d, &why));
  EXPECT_NE(why.find("unreadable"), std::string::npos);
  // Too few views.
  EXPECT_THROW(CalibrateIntrinsics({}, ParseTargetSpec("chessboard:9x6:0.025", "--target"), 640, 480,
                                   IntrinsicsOptions()),
               UnsolvableError);
  // The command: nothing written when no image is usable.
  const auto r = test::RunCellcal("intrinsics --images=" + tmp.path() +
                                  " --target=chessboard:9x6:0.025 --out=" + (tmp / "cam.yml"));
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("broken.png"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "cam.yml"));
  EXPECT_EQ(test::RunCellcal("intrinsics --images=" + tmp.path() +
                             " --target=chessboard:9x6 --out=" + (tmp / "cam.yml"))
                .exit_code,
            2);
}

}  // namespace
}  // namespace cellcal
