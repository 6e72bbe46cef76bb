// Intrinsic calibration: the published OpenCV sample calibration reproduced from its own images (read in
// place from ../shared when present), equality with OpenCV's calibrateCamera on the same detections, the
// ChArUco reference, the reported 1-sigma checked by Monte Carlo on synthetic views, rendered circle grids
// and an inverted ChArUco board calibrated end to end, the image coverage, and clear refusals of bad input.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <random>

#include "detect/detection.h"
#include "io/intrinsics_io.h"
#include "io/target_spec.h"
#include "problems/cell_problem.h"
#include "problems/errors.h"
#include "problems/simulation/render.h"
#include "problems/simulation/simulator.h"
#include "solver/coverage.h"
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

namespace cellcal {
namespace {

TEST(Command, WritesOpenCvAndRosFilesThatReadBack) {
  if (!std::filesystem::exists(kReal + "/opencv_chessboard"))
    GTEST_SKIP() << "shared real data not found at " << kReal;
  test::TempDir tmp;
  const std::string out = tmp / "left.yml";
  const auto r = test::RunCellcal(
      "intrinsics '--images=" + kReal +
      "/opencv_chessboard/left*.jpg' --target=chessboard:9x6:0.025 --fix_aspect_ratio --out=" + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const CameraIntrinsics cv_file = ReadIntrinsicsFile(out, IntrinsicsFormat::kAuto, out);
  const CameraIntrinsics ros_file =
      ReadIntrinsicsFile(tmp / "left_camera_info.yaml", IntrinsicsFormat::kAuto, "ros");
  EXPECT_NEAR(cv_file.fx_px, 535.91573, 0.5);
  EXPECT_NEAR(ros_file.fx_px, cv_file.fx_px, 1e-9);
  EXPECT_EQ(ros_file.distortion.size(), 5u);
  EXPECT_NE(r.out.find("outlier image"), std::string::npos) << "per-image RMS report expected";
}

}  // namespace
}  // namespace cellcal

namespace cellcal {
namespace {

TEST(Command, DropOutliersRecalibratesWithoutThem) {
  if (!std::filesystem::exists(kReal + "/opencv_chessboard"))
    GTEST_SKIP() << "shared real data not found at " << kReal;
  test::TempDir tmp;
  const auto r = test::RunCellcal(
      "intrinsics --json --drop_outliers '--images=" + kReal +
      "/opencv_chessboard/left*.jpg' --target=chessboard:9x6:0.025 --fix_aspect_ratio --out=" +
      (tmp / "c.yml"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"dropped_images\""), std::string::npos);
  EXPECT_EQ(r.out.find("left02.jpg\": "), std::string::npos)
      << "the dropped image has no per-image RMS any more";
}

}  // namespace
}  // namespace cellcal

namespace cellcal {
namespace {

// The eye_in_hand cell's views with its chessboard replaced by `board` (at the same pose), rendered and
// written to `dir` as PNG images, or as one MJPEG video `dir`/views.avi; returns the true intrinsics.
CameraIntrinsics RenderBoardViews(const TargetGeometry& board,
                                  const std::string& dir,
                                  bool inverted = false,
                                  bool video = false) {
  Simulation sim = Simulate("eye_in_hand", 5, {});
  sim.dataset.cell.targets[0].geometry = board;
  sim.dataset.observations.clear();  // the chessboard's; the images are all that is needed
  const CellProblem problem(sim.dataset, CellProblem::Frames::kAll);
  const std::vector<Pose> truth = problem.PosesFrom(sim.truth.frames);
  const CameraIntrinsics& in = sim.dataset.cell.cameras[0].intrinsics;
  std::filesystem::create_directories(dir);
  cv::VideoWriter writer;
  if (video)
    writer.open(dir + "/views.avi", cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10,
                cv::Size(in.width_px, in.height_px), /*isColor=*/false);
  for (int k = 0; k < problem.num_snapshots(); ++k) {
    const std::vector<unsigned char> px = RenderImage(problem, truth, k, 0, RenderOptions());
    cv::Mat image(in.height_px, in.width_px, CV_8U, const_cast<unsigned char*>(px.data()));
    if (inverted) image = 255 - image;
    if (video) {
      writer.write(image);
      continue;
    }
    char name[64];
    std::snprintf(name, sizeof(name), "/view_%02d.png", k);
    cv::imwrite(dir + name, image);
  }
  return in;
}

void ExpectCalibrates(const std::string& spec, const TargetGeometry& board) {
  test::TempDir tmp;
  const CameraIntrinsics truth = RenderBoardViews(board, tmp / "views");
  const std::string out = tmp / "cam.yml";
  const auto r = test::RunCellcal("intrinsics --images=" + (tmp / "views") + " --target=" + spec +
                                  " --json --out=" + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GE(j["failed_images"].size(), 0u);
  // Within 3 of the reported sigmas of the true values, and within 1 %.
  for (const auto& [key, value] : {std::pair<const char*, double>{"fx", truth.fx_px},
                                   {"fy", truth.fy_px},
                                   {"cx", truth.cx_px},
                                   {"cy", truth.cy_px}}) {
    const double estimated = j[std::string(key) + "_px"].get<double>(), sigma = j["sigma"][key].get<double>();
    EXPECT_LT(std::abs(estimated - value), 3 * sigma + 0.05)
        << spec << " " << key << " " << estimated << " vs " << value;
    EXPECT_LT(std::abs(estimated - value), 0.01 * truth.fx_px) << spec << " " << key;
  }
  // The file carries the full covariance that solve reads back.
  std::optional<Eigen::MatrixXd> covariance;
  ReadIntrinsicsFile(out, IntrinsicsFormat::kAuto, out, &covariance);
  ASSERT_TRUE(covariance.has_value());
  EXPECT_NEAR(std::sqrt((*covariance)(0, 0)), j["sigma"]["fx"].get<double>(), 1e-9);
}

TEST(RenderedBoards, SymmetricCircleGridCalibratesEndToEnd) {
  TargetGeometry g;
  g.kind = TargetKind::kCircleGrid;
  g.cols = 9, g.rows = 6, g.square_m = 0.03;
  ExpectCalibrates("circle_grid:9x6:0.03", g);
}

TEST(RenderedBoards, AsymmetricCircleGridCalibratesEndToEnd) {
  TargetGeometry g;
  g.kind = TargetKind::kAsymmetricCircleGrid;
  g.cols = 4, g.rows = 11, g.square_m = 0.02;
  ExpectCalibrates("asymmetric_circle_grid:4x11:0.02", g);
}

TEST(RenderedBoards, InvertedCharucoVideoCalibratesEndToEnd) {
  // A white-on-black ChArUco print filmed: one MJPEG video, no frames extracted by hand.
  TargetGeometry g;
  g.kind = TargetKind::kCharuco;
  g.cols = 9, g.rows = 6, g.square_m = 0.03, g.marker_side_m = 0.022, g.dictionary = "DICT_5X5_100";
  test::TempDir tmp;
  const CameraIntrinsics truth = RenderBoardViews(g, tmp / "views", /*inverted=*/true, /*video=*/true);
  const std::string spec = " --target=charuco:9x6:0.03:0.022:DICT_5X5_100 --json --out=";
  const auto r =
      test::RunCellcal("intrinsics --images=" + (tmp / "views/views.avi") + spec + (tmp / "c.yml"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GE(j["per_image_rms_px"].size(), 18u);  // the video's frames, named FILE#N
  EXPECT_TRUE(j["per_image_rms_px"].contains(tmp / "views/views.avi#0")) << j["per_image_rms_px"].dump();
  EXPECT_LT(std::abs(j["fx_px"].get<double>() - truth.fx_px), 3 * j["sigma"]["fx"].get<double>() + 0.05);
  EXPECT_LT(std::abs(j["cy_px"].get<double>() - truth.cy_px), 3 * j["sigma"]["cy"].get<double>() + 0.05);
  // Every other frame.
  const auto half = test::RunCellcal("intrinsics --frame_step=2 --images=" + (tmp / "views/views.avi") +
                                     spec + (tmp / "h.yml"));
  ASSERT_EQ(half.exit_code, 0) << half.err;
  EXPECT_EQ(nlohmann::json::parse(half.out)["per_image_rms_px"].size(), 10u);
}

TEST(Coverage, FewCellsAreNamedWithTheRadiusReached) {
  CameraIntrinsics in;
  in.width_px = 800, in.height_px = 500, in.fx_px = in.fy_px = 600, in.cx_px = 400, in.cy_px = 250;
  std::vector<Eigen::Vector2d> centre_only;
  for (int i = 0; i < 100; ++i) centre_only.emplace_back(350 + i % 10 * 10, 220 + i / 10 * 6);
  const ImageCoverage poor = MeasureCoverage(centre_only, in);
  EXPECT_LE(poor.cells_seen, 4);
  EXPECT_LT(poor.max_radius, 0.2);
  EXPECT_TRUE(poor.Poor());
  EXPECT_NE(poor.Describe().find("none near the corners of the image"), std::string::npos) << poor.Describe();
  std::vector<Eigen::Vector2d> everywhere;
  for (int y = 0; y < 50; ++y)
    for (int x = 0; x < 80; ++x) everywhere.emplace_back(5 + x * 10, 5 + y * 10);
  const ImageCoverage good = MeasureCoverage(everywhere, in);
  EXPECT_EQ(good.cells_seen, good.cells);
  EXPECT_GT(good.max_radius, 0.95);
  EXPECT_FALSE(good.Poor());
  EXPECT_EQ(good.Describe(), "");
}

}  // namespace
}  // namespace cellcal

namespace cellcal {
namespace {

// The views of `images` as a dataset: one fixed camera defining world at nominal intrinsics (no prior), the
// board on a free board mount per snapshot; for detect + solve --refine_intrinsics.
void WriteViewsDataset(const std::string& dir,
                       const std::vector<std::string>& images,
                       const std::string& target_yaml) {
  std::filesystem::create_directories(dir);
  test::WriteFile(
      dir + "/cell.yaml",
      "format: 1\nsessions: [s]\nboards: [board]\ncameras:\n  - name: cam\n    mount: world\n"
      "    intrinsics: {width_px: 640, height_px: 480, fx_px: 500, fy_px: 500, cx_px: 320, cy_px: 240, "
      "distortion: [0, 0, 0, 0, 0]}\n    pixel_noise_px: 0.3\n"
      "    extrinsics: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}\n    fixed: true\n"
      "targets:\n  - " +
          target_yaml +
          "\n    mount: board/board\n    offset: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}\n"
          "    offset_prior: fixed\nimages: {manifest: images.csv}\n");
  std::string snapshots = "snapshot,session\n", manifest = "snapshot,camera,file\n";
  for (size_t k = 0; k < images.size(); ++k) {
    snapshots += std::to_string(k) + ",s\n";
    manifest += std::to_string(k) + ",cam," + images[k] + "\n";
  }
  test::WriteFile(dir + "/snapshots.csv", snapshots);
  test::WriteFile(dir + "/images.csv", manifest);
}

// OpenCV's sample views give the same intrinsics through `cellcal intrinsics` and through detect + solve
// --refine_intrinsics started from nominal values (the same problem: declared noise, no corner dropped), to
// 0.05 px, with the same sigmas.
void ExpectSameThroughSolve(const std::string& glob,
                            const std::string& spec,
                            const std::string& target_yaml) {
  test::TempDir tmp;
  const auto calib = test::RunCellcal("intrinsics '--images=" + glob + "' --target=" + spec +
                                      " --json --out=" + (tmp / "c.yml"));
  ASSERT_EQ(calib.exit_code, 0) << calib.err;
  const auto j = nlohmann::json::parse(calib.out);
  WriteViewsDataset(tmp / "ds", ListImages(glob, "--images"), target_yaml);
  const auto det = test::RunCellcal("detect --quiet --dataset=" + (tmp / "ds"));
  ASSERT_EQ(det.exit_code, 0) << det.err;
  const auto solve = test::RunCellcal(
      "solve --quiet --refine_intrinsics --noise=declared --outlier_sigma=0 --dataset=" + (tmp / "ds") +
      " --out=" + (tmp / "r.yaml"));
  ASSERT_EQ(solve.exit_code, 0) << solve.err;
  const YAML::Node cam = YAML::LoadFile(tmp / "r.yaml")["intrinsics"]["cameras"]["cam"];
  for (const char* key : {"fx", "fy", "cx", "cy"}) {
    const std::string k = std::string(key) + "_px";
    EXPECT_NEAR(cam[k].as<double>(), j[k].get<double>(), 0.05) << spec << " " << key;
    EXPECT_NEAR(cam["sigma"][k].as<double>(), j["sigma"][key].get<double>(),
                0.05 * j["sigma"][key].get<double>())
        << spec << " " << key;
  }
  EXPECT_EQ(cam["sigma"]["source"].as<std::string>(), "estimated");
}

TEST(ThroughSolve, OpenCvChessboardGivesTheSameIntrinsics) {
  if (!std::filesystem::exists(kReal + "/opencv_chessboard"))
    GTEST_SKIP() << "shared real data not found at " << kReal;
  ExpectSameThroughSolve(kReal + "/opencv_chessboard/left*.jpg", "chessboard:9x6:0.025",
                         "name: board\n    kind: chessboard\n    cols: 9\n    rows: 6\n    square_m: 0.025");
}

TEST(ThroughSolve, OpenCvCharucoGivesTheSameIntrinsics) {
  if (!std::filesystem::exists(kReal + "/opencv_charuco"))
    GTEST_SKIP() << "shared real data not found at " << kReal;
  ExpectSameThroughSolve(kReal + "/opencv_charuco/img_0*.jpg", "charuco:5x7:0.04:0.02:DICT_6X6_250",
                         "name: board\n    kind: charuco\n    dictionary: DICT_6X6_250\n    first_id: 0\n"
                         "    squares_x: 5\n    squares_y: 7\n    square_m: 0.04\n    marker_side_m: 0.02");
}

}  // namespace
}  // namespace cellcal

namespace cellcal {
namespace {

// A symmetric circle grid reads the same under a half turn; with its origin dot printed larger, detection
// numbers it from that dot in every view: point 0 is found where point 0 truly projects, and it calibrates.
TEST(RenderedBoards, OriginDotFixesTheCircleGridsNumbering) {
  TargetGeometry g;
  g.kind = TargetKind::kCircleGrid;
  g.cols = 9, g.rows = 6, g.square_m = 0.03, g.origin_dot = true;
  test::TempDir tmp;
  RenderBoardViews(g, tmp / "views");
  // Where point 0 truly projects in each view: a zero observation of it per snapshot, minus its error.
  Simulation sim = Simulate("eye_in_hand", 5, {});
  sim.dataset.cell.targets[0].geometry = g;
  sim.dataset.observations.clear();
  for (size_t k = 0; k < sim.dataset.snapshots.size(); ++k)
    sim.dataset.observations.push_back({static_cast<int>(k), 0, 0, 0, 0.0, 0.0});
  const CellProblem problem(sim.dataset, CellProblem::Frames::kAll);
  const std::vector<Eigen::Vector2d> errors =
      ReprojectionErrors(problem, problem.PosesFrom(sim.truth.frames));
  int found = 0, plain_found = 0, plain_flipped = 0;
  TargetGeometry plain = g;
  plain.origin_dot = false;
  for (size_t k = 0; k < sim.dataset.snapshots.size(); ++k) {
    char name[64];
    std::snprintf(name, sizeof(name), "views/view_%02zu.png", k);
    const cv::Mat image = cv::imread(tmp / name, cv::IMREAD_GRAYSCALE);
    const Eigen::Vector2d truth = -errors[k];
    const ImageDetections p = DetectTargets(image, {plain});
    if (!p.targets.empty()) ++plain_found;
    if (!p.targets.empty() && (p.targets[0].pixels_px[0] - truth).norm() > 10) ++plain_flipped;
    const ImageDetections d = DetectTargets(image, {g});
    if (d.targets.empty()) continue;
    ++found;
    EXPECT_LT((d.targets[0].pixels_px[0] - truth).norm(), 1.0) << name;
  }
  // Found wherever the plain reading of the same grid finds it.
  EXPECT_EQ(found, plain_found);
  EXPECT_GT(plain_flipped, 0) << "no view shows the half turn the origin dot is there to resolve";
  const auto r = test::RunCellcal("intrinsics --images=" + (tmp / "views") +
                                  " --target=circle_grid:9x6:0.03:origin --json --out=" + (tmp / "c.yml"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

}  // namespace
}  // namespace cellcal
