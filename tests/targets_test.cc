// Target point layouts against OpenCV 4.6's own objects: ChArUco chessboard corners, GridBoard marker
// corners, and the single-marker corner order (checked by cv::aruco::estimatePoseSingleMarkers recovering a
// known pose).
#include "problems/targets.h"

#include <gtest/gtest.h>

#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>

#include "problems/camera_model.h"
#include "problems/geometry.h"

namespace cellcal {
namespace {

TEST(Targets, CharucoCornersMatchOpenCv) {
  TargetGeometry g;
  g.kind = TargetKind::kCharuco;
  g.cols = 7, g.rows = 5, g.square_m = 0.03, g.marker_side_m = 0.022, g.dictionary = "DICT_5X5_100";
  auto board = cv::aruco::CharucoBoard::create(7, 5, 0.03f, 0.022f,
                                               cv::aruco::getPredefinedDictionary(cv::aruco::DICT_5X5_100));
  const auto pts = g.Points();
  ASSERT_EQ(pts.size(), board->chessboardCorners.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    EXPECT_EQ(pts[i].id, static_cast<int>(i));
    const cv::Point3f& c = board->chessboardCorners[i];
    EXPECT_NEAR(pts[i].position_m.x(), c.x, 1e-6);
    EXPECT_NEAR(pts[i].position_m.y(), c.y, 1e-6);
    EXPECT_NEAR(pts[i].position_m.z(), c.z, 1e-6);
  }
  // Marker ids on the board: OpenCV puts one in every white square.
  EXPECT_EQ(g.MarkerIds().size(), board->ids.size());
}

TEST(Targets, ArucoGridCornersMatchOpenCv) {
  TargetGeometry g;
  g.kind = TargetKind::kArucoGrid;
  g.cols = 3, g.rows = 2, g.marker_side_m = 0.1, g.separation_m = 0.02, g.marker_id = 10,
  g.dictionary = "DICT_ARUCO_ORIGINAL";
  auto board = cv::aruco::GridBoard::create(
      3, 2, 0.1f, 0.02f, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_ARUCO_ORIGINAL), 10);
  const auto pts = g.Points();
  ASSERT_EQ(pts.size(), 4 * board->objPoints.size());
  for (size_t m = 0; m < board->objPoints.size(); ++m) {
    EXPECT_EQ(g.MarkerIds()[m], board->ids[m]);
    for (int c = 0; c < 4; ++c) {
      EXPECT_EQ(pts[4 * m + c].id, static_cast<int>(4 * m + c));
      EXPECT_NEAR(pts[4 * m + c].position_m.x(), board->objPoints[m][c].x, 1e-6);
      EXPECT_NEAR(pts[4 * m + c].position_m.y(), board->objPoints[m][c].y, 1e-6);
    }
  }
}

TEST(Targets, MarkerCornerOrderMatchesEstimatePoseSingleMarkers) {
  TargetGeometry g;
  g.kind = TargetKind::kMarker;
  g.marker_side_m = 0.05;
  CameraIntrinsics in;
  in.width_px = 640, in.height_px = 480, in.fx_px = in.fy_px = 600, in.cx_px = 320, in.cy_px = 240;
  const Pose camera_from_marker(QuaternionFromRotationVector({2.9, 0.3, -0.2}),
                                Eigen::Vector3d(0.02, -0.01, 0.4));
  std::vector<cv::Point2f> corners;
  for (const auto& p : g.Points()) {
    Eigen::Vector2d uv;
    ASSERT_TRUE(Project(in, camera_from_marker * p.position_m, &uv));
    corners.emplace_back(static_cast<float>(uv.x()), static_cast<float>(uv.y()));
  }
  std::vector<cv::Vec3d> rvecs, tvecs;
  const cv::Matx33d k(600, 0, 320, 0, 600, 240, 0, 0, 1);
  cv::aruco::estimatePoseSingleMarkers(std::vector<std::vector<cv::Point2f>>{corners}, 0.05f, k,
                                       cv::noArray(), rvecs, tvecs);
  ASSERT_EQ(rvecs.size(), 1u);
  const Eigen::Quaterniond q = QuaternionFromRotationVector({rvecs[0][0], rvecs[0][1], rvecs[0][2]});
  EXPECT_LT(RadToDeg(RotationAngle(q.conjugate() * camera_from_marker.rotation)), 0.05);
  EXPECT_LT((Eigen::Vector3d(tvecs[0][0], tvecs[0][1], tvecs[0][2]) - camera_from_marker.translation).norm(),
            1e-4);
  // The marker faces the camera: its +z normal points towards it.
  EXPECT_LT((camera_from_marker.rotation * *g.FrontNormal()).z(), 0);
}

TEST(Targets, GridLayoutsAndCounts) {
  TargetGeometry c;
  c.kind = TargetKind::kAsymmetricCircleGrid;
  c.cols = 4, c.rows = 11, c.square_m = 0.02;
  const auto pts = c.Points();
  ASSERT_EQ(pts.size(), 44u);
  EXPECT_EQ(c.NumPoints(), 44);
  // OpenCV's asymmetric layout: ((2c + r % 2) s, r s).
  EXPECT_NEAR(pts[1 * 4 + 2].position_m.x(), (2 * 2 + 1) * 0.02, 1e-12);
  EXPECT_NEAR(pts[1 * 4 + 2].position_m.y(), 0.02, 1e-12);
  TargetGeometry cb;
  cb.kind = TargetKind::kChessboard;
  cb.cols = 9, cb.rows = 6, cb.square_m = 0.025;
  EXPECT_EQ(cb.Points().size(), 54u);
  EXPECT_NEAR(cb.Points()[53].position_m.x(), 8 * 0.025, 1e-12);
  EXPECT_TRUE(cb.DetectedWhole());
  EXPECT_FALSE(DictionarySize("DICT_9X9_50").has_value());
  EXPECT_EQ(*DictionarySize("DICT_ARUCO_ORIGINAL"), 1024);
  EXPECT_EQ(*DictionarySize("DICT_APRILTAG_36h11"), 587);
}

TEST(Targets, DictionarySizesMatchOpenCv) {
  const std::vector<std::pair<std::string, int>> ids = {
      {"DICT_4X4_50", cv::aruco::DICT_4X4_50},
      {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000},
      {"DICT_6X6_250", cv::aruco::DICT_6X6_250},
      {"DICT_7X7_100", cv::aruco::DICT_7X7_100},
      {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL},
      {"DICT_APRILTAG_16h5", cv::aruco::DICT_APRILTAG_16h5},
      {"DICT_APRILTAG_25h9", cv::aruco::DICT_APRILTAG_25h9},
      {"DICT_APRILTAG_36h10", cv::aruco::DICT_APRILTAG_36h10},
      {"DICT_APRILTAG_36h11", cv::aruco::DICT_APRILTAG_36h11}};
  for (const auto& [name, id] : ids)
    EXPECT_EQ(*DictionarySize(name), cv::aruco::getPredefinedDictionary(id)->bytesList.rows) << name;
}

}  // namespace
}  // namespace cellcal
