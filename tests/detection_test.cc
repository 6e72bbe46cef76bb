// The one detection path against rendered images with known truth: white-on-black prints give the same
// corners as the ordinary print (and as many), a ChArUco board loses none of its corners to the inverted
// pass, and a chessboard whose colours tell its ends apart keeps its numbering when the image is turned
// upside down.
#include "detect/detection.h"

#include <gtest/gtest.h>

#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "problems/cell_problem.h"
#include "problems/simulation/render.h"
#include "problems/simulation/simulator.h"

namespace cellcal {
namespace {

// Image (snapshot k, camera c) of a simulated dataset, rendered at its true poses.
cv::Mat Render(const Simulation& sim, int k, int c) {
  const CellProblem problem(sim.dataset, CellProblem::Frames::kAll);
  const std::vector<unsigned char> px =
      RenderImage(problem, problem.PosesFrom(sim.truth.frames), k, c, RenderOptions());
  const CameraIntrinsics& in = sim.dataset.cell.cameras[c].intrinsics;
  return cv::Mat(in.height_px, in.width_px, CV_8U, const_cast<unsigned char*>(px.data())).clone();
}

std::vector<TargetGeometry> Geometries(const Cell& cell) {
  std::vector<TargetGeometry> out;
  for (const Target& t : cell.targets) out.push_back(t.geometry);
  return out;
}

// Every observation of the simulation in image (k, c), by target and point id.
std::map<std::pair<int, int>, Eigen::Vector2d> TruePixels(const Simulation& sim, int k, int c) {
  std::map<std::pair<int, int>, Eigen::Vector2d> out;
  for (const Observation& o : sim.dataset.observations)
    if (o.snapshot == k && o.camera == c) out[{o.target, o.point}] = Eigen::Vector2d(o.u_px, o.v_px);
  return out;
}

TEST(Detection, InvertedCharucoGivesTheSameCornersAsTheOrdinaryPrint) {
  SimulationOverrides ov;
  ov.pixel_noise_px = 0;
  ov.snapshots = 3;
  const Simulation sim = Simulate("eye_to_hand", 4, ov);  // a 7x5 ChArUco board on the flange
  const std::vector<TargetGeometry> targets = Geometries(sim.dataset.cell);
  int compared = 0;
  for (int k = 0; k < 3; ++k)
    for (int c = 0; c < 1; ++c) {
      const auto truth = TruePixels(sim, k, c);
      if (truth.size() < 20) continue;
      const cv::Mat image = Render(sim, k, c);
      const ImageDetections normal = DetectTargets(image, targets);
      const ImageDetections inverted = DetectTargets(255 - image, targets);
      ASSERT_EQ(normal.targets.size(), 1u) << "snapshot " << k << " camera " << c;
      ASSERT_EQ(inverted.targets.size(), 1u);
      // Nothing lost to duplicate ids: every corner the simulator says is visible.
      EXPECT_EQ(normal.targets[0].ids.size(), truth.size()) << "snapshot " << k << " camera " << c;
      EXPECT_EQ(inverted.targets[0].ids, normal.targets[0].ids);
      for (size_t i = 0; i < normal.targets[0].ids.size(); ++i) {
        EXPECT_LT((inverted.targets[0].pixels_px[i] - normal.targets[0].pixels_px[i]).norm(), 0.05);
        const auto it = truth.find({0, normal.targets[0].ids[i]});
        if (it != truth.end()) {
          EXPECT_LT((normal.targets[0].pixels_px[i] - it->second).norm(), 1.5);
        }
      }
      ++compared;
    }
  EXPECT_GE(compared, 3);
}

TEST(Detection, InvertedMarkersAreFound) {
  SimulationOverrides ov;
  ov.pixel_noise_px = 0;
  const Simulation sim = Simulate("paper_cell", 4, ov);
  const std::vector<TargetGeometry> targets = Geometries(sim.dataset.cell);
  const cv::Mat image = Render(sim, 0, 2);  // the arm camera close to the box
  const ImageDetections normal = DetectTargets(image, targets);
  const ImageDetections inverted = DetectTargets(255 - image, targets);
  ASSERT_GE(normal.targets.size(), 2u);
  ASSERT_EQ(inverted.targets.size(), normal.targets.size());
  for (size_t t = 0; t < normal.targets.size(); ++t) {
    EXPECT_EQ(inverted.targets[t].target, normal.targets[t].target);
    EXPECT_EQ(inverted.targets[t].ids, normal.targets[t].ids);
  }
}

TEST(Detection, AnAsymmetricChessboardKeepsItsNumberingUpsideDown) {
  SimulationOverrides ov;
  ov.pixel_noise_px = 0;
  const Simulation sim = Simulate("eye_in_hand", 2, ov);  // a 9x6 chessboard: 9 + 6 is odd
  const std::vector<TargetGeometry> targets = Geometries(sim.dataset.cell);
  int compared = 0;
  for (int k = 0; k < 8; ++k) {
    const auto truth = TruePixels(sim, k, 0);
    if (truth.empty()) continue;
    const cv::Mat image = Render(sim, k, 0);
    cv::Mat turned;
    cv::rotate(image, turned, cv::ROTATE_180);
    const ImageDetections upright = DetectTargets(image, targets),
                          upside_down = DetectTargets(turned, targets);
    ASSERT_EQ(upright.targets.size(), 1u);
    ASSERT_EQ(upside_down.targets.size(), 1u);
    const TargetDetection &a = upright.targets[0], &b = upside_down.targets[0];
    ASSERT_EQ(a.ids.size(), 54u);
    for (size_t i = 0; i < a.ids.size(); ++i) {
      // The board's own numbering, whichever way up the image: corner i agrees with the truth ...
      EXPECT_LT((a.pixels_px[i] - truth.at({0, a.ids[i]})).norm(), 2.0)
          << "snapshot " << k << " corner " << i;
      // (a corner numbered from the other end is a board's length away) ... and in the turned image it sits
      // where the half turn puts it.
      const Eigen::Vector2d expected(image.cols - 1 - a.pixels_px[i].x(),
                                     image.rows - 1 - a.pixels_px[i].y());
      EXPECT_EQ(b.ids[i], a.ids[i]);
      EXPECT_LT((b.pixels_px[i] - expected).norm(), 0.05) << "snapshot " << k << " corner " << i;
    }
    ++compared;
  }
  EXPECT_GE(compared, 5);
}

// A marker id printed twice in one image (issue 24: reported as an id "no target in cell.yaml has"): both
// copies left out and counted as duplicated, the other marker found, nothing called unconfigured.
TEST(Detection, AnIdSeenTwiceIsCountedAsADuplicate) {
  cv::Mat image(480, 640, CV_8U, cv::Scalar(255));
  const auto dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
  auto place = [&](int id, int x, int y) {
    cv::Mat m;
    cv::aruco::drawMarker(dict, id, 120, m, 1);
    m.copyTo(image(cv::Rect(x, y, 120, 120)));
  };
  place(5, 40, 60);
  place(5, 240, 60);
  place(7, 440, 60);
  auto marker = [](int id) {
    TargetGeometry g;
    g.kind = TargetKind::kMarker;
    g.dictionary = "DICT_4X4_50";
    g.marker_id = id;
    g.marker_side_m = 0.05;
    return g;
  };
  const ImageDetections d = DetectTargets(image, {marker(5), marker(7)});
  ASSERT_EQ(d.targets.size(), 1u);
  EXPECT_EQ(d.targets[0].target, 1) << "the marker with id 7";
  EXPECT_EQ(d.duplicated_markers, 2);
  ASSERT_EQ(d.duplicated_ids.size(), 1u);
  EXPECT_EQ(d.duplicated_ids[0], std::make_pair(std::string("DICT_4X4_50"), 5));
  EXPECT_EQ(d.unconfigured_markers, 0);
}

TEST(Detection, AnImageTooSmallForTheDetectorsIsAnErrorNotACrash) {
  const cv::Mat tiny(8, 8, CV_8U, cv::Scalar(128));
  ImageDetections d;
  std::string error;
  // Through the file path: write it first.
  const std::string path = ::testing::TempDir() + "/tiny.png";
  ASSERT_TRUE(cv::imwrite(path, tiny));
  TargetGeometry board;
  board.kind = TargetKind::kChessboard;
  board.cols = 9, board.rows = 6, board.square_m = 0.02;
  TargetGeometry marker;
  marker.kind = TargetKind::kMarker;
  marker.dictionary = "DICT_4X4_50";
  marker.marker_side_m = 0.02;
  const bool ok = DetectInImageFile(path, {board, marker}, &d, &error);
  if (ok)
    EXPECT_TRUE(d.targets.empty());
  else
    EXPECT_NE(error.find("8x8"), std::string::npos) << error;
}

}  // namespace
}  // namespace cellcal
