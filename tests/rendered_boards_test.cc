// Boards the real sample data lack, rendered and calibrated end to end through `cellcal intrinsics`: a
// symmetric and an asymmetric circle grid, an inverted ChArUco board from a video, and a symmetric grid whose
// origin dot fixes its numbering against the half turn.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "detect/detection.h"
#include "io/intrinsics_io.h"
#include "problems/cell_problem.h"
#include "problems/simulation/render.h"
#include "problems/simulation/simulator.h"
#include "test_util.h"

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
