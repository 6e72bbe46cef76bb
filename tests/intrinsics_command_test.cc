// `cellcal intrinsics` on OpenCV's sample chessboard views (read in place from ../shared when present): the
// OpenCV and ROS files it writes read back alike, and by default it recalibrates without the image it names
// as an outlier (--nodrop_outliers keeps it, as OpenCV's calibrateCamera does).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "io/intrinsics_io.h"
#include "test_util.h"

namespace cellcal {
namespace {

const std::string kReal = std::string(CELLCAL_SHARED_DIR) + "/datasets/real";

TEST(Command, WritesOpenCvAndRosFilesThatReadBack) {
  if (!std::filesystem::exists(kReal + "/opencv_chessboard"))
    GTEST_SKIP() << "shared real data not found at " << kReal;
  test::TempDir tmp;
  const std::string out = tmp / "left.yml";
  const auto r = test::RunCellcal(
      "intrinsics --nodrop_outliers '--images=" + kReal +
      "/opencv_chessboard/left*.jpg' --target=chessboard:9x6:0.025 --fix_aspect_ratio --out=" + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const CameraIntrinsics cv_file = ReadIntrinsicsFile(out, IntrinsicsFormat::kAuto, out);
  const CameraIntrinsics ros_file =
      ReadIntrinsicsFile(tmp / "left_camera_info.yaml", IntrinsicsFormat::kAuto, "ros");
  EXPECT_NEAR(cv_file.fx_px, 535.91573, 0.5);
  EXPECT_NEAR(ros_file.fx_px, cv_file.fx_px, 1e-9);
  EXPECT_EQ(ros_file.distortion.size(), 5u);
  EXPECT_NE(r.out.find("outlier image (RMS beyond 3x the median), still used"), std::string::npos)
      << "per-image RMS report expected";
}

TEST(Command, ByDefaultTheOutlierImageIsLeftOutSayingSo) {
  if (!std::filesystem::exists(kReal + "/opencv_chessboard"))
    GTEST_SKIP() << "shared real data not found at " << kReal;
  test::TempDir tmp;
  const auto r = test::RunCellcal("intrinsics '--images=" + kReal +
                                  "/opencv_chessboard/left*.jpg' --target=chessboard:9x6:0.025 "
                                  "--fix_aspect_ratio --out=" +
                                  (tmp / "c.yml"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("left out as an outlier"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("left02.jpg"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("still used"), std::string::npos) << r.out;
}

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
