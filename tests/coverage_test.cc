// The image coverage of a camera's points (solver/coverage.h): points only near the centre are named poor
// with the radius reached; points everywhere cover every cell.
#include "solver/coverage.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace cellcal {
namespace {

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
