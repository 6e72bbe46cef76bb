// `cellcal intrinsics` on OpenCV's sample chessboard views (read in place from ../shared when present): the
// OpenCV and ROS files it writes read back alike, and by default it recalibrates without the image it names
// as an outlier (--nodrop_outliers keeps it, as OpenCV's calibrateCamera does, and the file records it as
// used: a solve that reads such a file says so in its verdict).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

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
  const std::vector<std::string> flagged = ReadFlaggedImages(out);
  ASSERT_EQ(flagged.size(), 1u);
  EXPECT_NE(flagged[0].find("left02.jpg"), std::string::npos) << flagged[0];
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
  EXPECT_TRUE(ReadFlaggedImages(tmp / "c.yml").empty());
}

// The same images give the same bytes (issue 24: the last ~9 digits moved between runs, even on one core),
// run after run, with the thread count left out or given as 1; --threads=2 reads the images in parallel to
// the same calibration within 1e-8 px.
TEST(Command, TheSameImagesGiveTheSameBytes) {
  if (!std::filesystem::exists(kReal + "/opencv_chessboard"))
    GTEST_SKIP() << "shared real data not found at " << kReal;
  test::TempDir tmp;
  const std::string args =
      "intrinsics '--images=" + kReal + "/opencv_chessboard/left*.jpg' --target=chessboard:9x6:0.025 --out=";
  auto bytes = [](const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  };
  std::string first;
  for (int run = 0; run < 4; ++run) {
    const std::string out = tmp / ("run" + std::to_string(run) + ".yml");
    ASSERT_EQ(test::RunCellcal(args + out + (run % 2 ? " --threads=1" : "")).exit_code, 0);
    if (run == 0) first = bytes(out);
    EXPECT_EQ(bytes(out), first) << "run " << run;
  }
  const std::string parallel = tmp / "parallel.yml";
  ASSERT_EQ(test::RunCellcal(args + parallel + " --threads=2").exit_code, 0);
  const CameraIntrinsics a = ReadIntrinsicsFile(tmp / "run0.yml", IntrinsicsFormat::kAuto, "a"),
                         b = ReadIntrinsicsFile(parallel, IntrinsicsFormat::kAuto, "b");
  EXPECT_NEAR(a.fx_px, b.fx_px, 1e-8);
  EXPECT_NEAR(a.cy_px, b.cy_px, 1e-8);
}

TEST(Command, MaxViewsKeepsTheChosenViewsSayingSo) {
  const auto bad = test::RunCellcal(
      "intrinsics --images=x --target=chessboard:9x6:0.025 --out=/tmp/x.yml "
      "--max_views=-1");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--max_views=-1"), std::string::npos) << bad.err;
  if (!std::filesystem::exists(kReal + "/opencv_chessboard"))
    GTEST_SKIP() << "shared real data not found at " << kReal;
  test::TempDir tmp;
  const auto r = test::RunCellcal(
      "intrinsics --json --max_views=6 '--images=" + kReal +
      "/opencv_chessboard/left*.jpg' --target=chessboard:9x6:0.025 --out=" + (tmp / "c.yml"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("kept 6 of 13 views"), std::string::npos) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_LE(j["per_image_rms_px"].size(), 6u);
}

// A camera whose intrinsics file records images its calibration flagged and used: the solve's verdict names
// it (a caution), and without the record it does not.
TEST(Command, SolveNamesIntrinsicsThatUsedFlaggedImages) {
  test::TempDir tmp;
  const std::string d = tmp / "rig";
  ASSERT_EQ(test::RunCellcal("simulate --scenario=multi_camera --seed=1 --out=" + d).exit_code, 0);
  const std::string line =
      "intrinsics: {width_px: 1280, height_px: 800, fx_px: 900, fy_px: 900, cx_px: 640, cy_px: 400, "
      "distortion: [-0.05, 0.02, 0, 0, 0]}\n    pixel_noise_px: 0.5\n  - name: cam_2";
  auto write = [&](const std::string& flagged) {
    test::WriteFile(d + "/cam_1.yml",
                    "%YAML:1.0\n---\nimage_width: 1280\nimage_height: 800\n"
                    "camera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n"
                    "  data: [900., 0., 640., 0., 900., 400., 0., 0., 1.]\n"
                    "distortion_coefficients: !!opencv-matrix\n  rows: 1\n  cols: 5\n"
                    "  dt: d\n  data: [-0.05, 0.02, 0., 0., 0.]\n" +
                        flagged);
  };
  ASSERT_TRUE(test::EditFile(d + "/cell.yaml", line,
                             "intrinsics_file: {path: cam_1.yml}\n    pixel_noise_px: 0.5\n  - name: cam_2"))
      << "the scenario's cam_1 entry changed";
  write("flagged_images_used: [ \"img_07.png\", \"img_11.png\" ]\n");
  const auto flagged = test::RunCellcal("solve --json --dataset=" + d + " --out=" + (tmp / "r.yaml"));
  ASSERT_EQ(flagged.exit_code, 0) << flagged.err;
  EXPECT_NE(flagged.out.find("cam_1's intrinsics"), std::string::npos) << flagged.out;
  EXPECT_NE(flagged.out.find("used 2 image(s) it flagged as outliers itself (img_07.png, img_11.png)"),
            std::string::npos);
  write("");
  const auto clean = test::RunCellcal("solve --json --dataset=" + d + " --out=" + (tmp / "r.yaml"));
  ASSERT_EQ(clean.exit_code, 0) << clean.err;
  EXPECT_EQ(clean.out.find("flagged as outliers itself"), std::string::npos);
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
