// cellcal detect on real images (the OpenCV ChArUco samples, read in place from ../shared when present): the
// board is found in every image, the observations validate and solve to sub-pixel residuals; a manifest naming a
// missing file or an image of the wrong size is refused and nothing is written.
#include <filesystem>

#include <gtest/gtest.h>

#include "io/dataset_io.h"
#include "test_util.h"

namespace cellcal {
namespace {

const std::string kCharuco = std::string(CELLCAL_SHARED_DIR) + "/datasets/real/opencv_charuco";

std::string CharucoCell(const std::string& images_yaml, int width) {
  return "format: 1\nboards: [hand]\ncameras:\n"
         "  - {name: cam, mount: world, pixel_noise_px: 0.2, fixed: true, extrinsics: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]},\n"
         "     intrinsics: {width_px: " + std::to_string(width) + ", height_px: 480, fx_px: 452.51, fy_px: 456.77, cx_px: 317.70, cy_px: 277.75,\n"
         "                  distortion: [0.12137, -1.08547, 0.000118, -0.000462, 2.95426]}}\n"
         "targets:\n"
         "  - {name: board, kind: charuco, squares_x: 5, squares_y: 7, square_m: 0.04, marker_side_m: 0.02, dictionary: DICT_6X6_250,\n"
         "     mount: board/hand, offset: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}, offset_prior: fixed}\n"
         "  - {name: stray, kind: marker, dictionary: DICT_6X6_250, id: 200, side_mm: 30, mount: world}\n" +
         images_yaml;
}

TEST(Detect, RealCharucoImagesDetectValidateAndSolve) {
  if (!std::filesystem::exists(kCharuco)) GTEST_SKIP() << "shared real data not found at " << kCharuco;
  test::TempDir tmp;
  test::WriteFile(tmp / "cell.yaml", CharucoCell("images: {pattern: \"" + kCharuco + "/img_0{snapshot}.jpg\", camera: cam}\n", 640));
  test::WriteFile(tmp / "snapshots.csv", "snapshot,session\n0,default\n1,default\n2,default\n3,default\n");
  const auto det = test::RunCellcal("detect --quiet --dataset=" + tmp.path());
  ASSERT_EQ(det.exit_code, 0) << det.err;
  const Dataset d = ReadDataset(tmp.path());
  std::vector<int> per_image(4, 0);
  for (const Observation& o : d.observations) {
    EXPECT_EQ(d.cell.targets[o.target].name, "board");  // the unseen stray marker gets nothing
    ++per_image[o.snapshot];
  }
  for (int n : per_image) EXPECT_GE(n, 12);
  // The corners are consistent with one board pose per image: sub-pixel residuals.
  const auto solve = test::RunCellcal("solve --quiet --dataset=" + tmp.path() + " --out=" + (tmp / "r.yaml"));
  ASSERT_EQ(solve.exit_code, 0) << solve.err;
  const std::string result = test::ReadFile(tmp / "r.yaml");
  const size_t at = result.find("overall: {points: ");
  ASSERT_NE(at, std::string::npos);
  const double rms = std::stod(result.substr(result.find("rms_px: ", at) + 8));
  EXPECT_LT(rms, 0.3);
}

TEST(Detect, BadManifestsAreRefusedAndNothingIsWritten) {
  if (!std::filesystem::exists(kCharuco)) GTEST_SKIP() << "shared real data not found at " << kCharuco;
  test::TempDir tmp;
  test::WriteFile(tmp / "snapshots.csv", "snapshot,session\n0,default\n1,default\n");
  // A manifest naming a missing file.
  test::WriteFile(tmp / "images.csv", "snapshot,camera,file\n0,cam," + kCharuco + "/img_00.jpg\n1,cam,no_such_image.jpg\n");
  test::WriteFile(tmp / "cell.yaml", CharucoCell("images: {manifest: images.csv}\n", 640));
  auto r = test::RunCellcal("detect --quiet --dataset=" + tmp.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no_such_image.jpg"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "observations.csv"));
  // An unknown camera in the manifest.
  test::WriteFile(tmp / "images.csv", "snapshot,camera,file\n0,nocam," + kCharuco + "/img_00.jpg\n");
  r = test::RunCellcal("detect --quiet --dataset=" + tmp.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("images.csv:2"), std::string::npos) << r.err;
  // An image whose size is not the camera's.
  test::WriteFile(tmp / "images.csv", "snapshot,camera,file\n0,cam," + kCharuco + "/img_00.jpg\n");
  test::WriteFile(tmp / "cell.yaml", CharucoCell("images: {manifest: images.csv}\n", 1280));
  r = test::RunCellcal("detect --quiet --dataset=" + tmp.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("640x480"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "observations.csv"));
  // An unreadable image.
  test::WriteFile(tmp / "broken.jpg", "not a jpeg");
  test::WriteFile(tmp / "images.csv", "snapshot,camera,file\n0,cam,broken.jpg\n");
  test::WriteFile(tmp / "cell.yaml", CharucoCell("images: {manifest: images.csv}\n", 640));
  r = test::RunCellcal("detect --quiet --dataset=" + tmp.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("broken.jpg"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace cellcal
