// OpenCV's sample views (read in place from ../shared when present) give the same intrinsics through
// `cellcal intrinsics` and through detect + solve --refine_intrinsics, with the same sigmas.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/target_spec.h"
#include "test_util.h"

namespace cellcal {
namespace {

const std::string kReal = std::string(CELLCAL_SHARED_DIR) + "/datasets/real";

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
// --refine_intrinsics started from nominal values (the same problem: declared noise, no corner or image
// dropped), to
// 0.05 px, with the same sigmas.
void ExpectSameThroughSolve(const std::string& glob,
                            const std::string& spec,
                            const std::string& target_yaml) {
  test::TempDir tmp;
  const auto calib = test::RunCellcal("intrinsics --nodrop_outliers '--images=" + glob +
                                      "' --target=" + spec + " --json --out=" + (tmp / "c.yml"));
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
