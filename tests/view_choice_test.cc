// The choice of calibration views (solver/view_choice.h): a "video" of 100 views of a 9x6 chessboard in which
// 90 frames hold the board still in front of the camera and 10 move it into the image's corners and tilt it.
// Choosing 15 must keep the 10 that differ and cover more of the image than every 7th frame does; a set no
// larger than asked is kept whole.
#include "solver/view_choice.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "io/target_spec.h"
#include "problems/camera_model.h"
#include "problems/geometry.h"
#include "solver/coverage.h"

namespace cellcal {
namespace {

CameraIntrinsics Camera640() {
  CameraIntrinsics k;
  k.width_px = 640, k.height_px = 480;
  k.fx_px = k.fy_px = 600, k.cx_px = 320, k.cy_px = 240;
  return k;
}

CalibrationView ViewAt(const TargetGeometry& board, const Pose& camera_from_board, int index) {
  CalibrationView v;
  v.name = "frame#" + std::to_string(index);
  for (const TargetPoint& p : board.Points()) {
    Eigen::Vector2d uv;
    if (!Project(Camera640(), camera_from_board * p.position_m, &uv)) continue;
    if (uv.x() < 0 || uv.y() < 0 || uv.x() >= 640 || uv.y() >= 480) continue;
    v.ids.push_back(p.id);
    v.pixels.push_back(uv);
  }
  return v;
}

int CellsCovered(const std::vector<CalibrationView>& views, const std::vector<int>& chosen) {
  std::vector<Eigen::Vector2d> pixels;
  for (int i : chosen) pixels.insert(pixels.end(), views[i].pixels.begin(), views[i].pixels.end());
  return MeasureCoverage(pixels, Camera640()).cells_seen;
}

TEST(ViewChoice, KeepsTheViewsThatDifferAndCoversMore) {
  const TargetGeometry board = ParseTargetSpec("chessboard:9x6:0.025", "--target");
  // The board's centre 0.1 m by 0.0625 m from its origin; frontal at 0.5 m, centred.
  const Eigen::Vector3d centre(0.1, 0.0625, 0);
  auto pose = [&](double rx, double ry, double x, double y, double z) {
    const Eigen::Quaterniond q = QuaternionFromRotationVector(Eigen::Vector3d(rx, ry, 0));
    return Pose(q, Eigen::Vector3d(x, y, z) - q * centre);
  };
  std::vector<CalibrationView> views;
  std::vector<int> distinct;
  for (int i = 0; i < 100; ++i) {
    if (i % 10 == 5) {
      const int k = i / 10;  // 0..9: into the corners and edges, tilted
      const double sx = (k % 2 ? 1 : -1), sy = (k % 4 < 2 ? 1 : -1);
      views.push_back(ViewAt(board, pose(0.5 * sy, 0.5 * sx, 0.17 * sx, 0.12 * sy, 0.45 + 0.03 * k), i));
      distinct.push_back(i);
    } else {
      views.push_back(ViewAt(board, pose(0.001 * (i % 3), 0, 0, 0, 0.5 + 1e-4 * i), i));
    }
    ASSERT_GE(views.back().pixels.size(), 20u) << i;
  }
  const std::vector<int> chosen = ChooseViews(views, board, 640, 480, 15);
  ASSERT_EQ(chosen.size(), 15u);
  for (int d : distinct) EXPECT_NE(std::find(chosen.begin(), chosen.end(), d), chosen.end()) << "view " << d;
  std::vector<int> every_seventh;
  for (int i = 0; i < 100 && every_seventh.size() < 15; i += 7) every_seventh.push_back(i);
  EXPECT_GT(CellsCovered(views, chosen), CellsCovered(views, every_seventh));
  // Nothing to choose: every view, in order.
  const std::vector<int> all =
      ChooseViews(std::vector<CalibrationView>(views.begin(), views.begin() + 5), board, 640, 480, 15);
  EXPECT_EQ(all, (std::vector<int>{0, 1, 2, 3, 4}));
}

}  // namespace
}  // namespace cellcal
