// Intrinsics files: OpenCV FileStorage in YAML and XML (written here by cv::FileStorage), ROS camera_info,
// the published OpenCV sample calibration (read in place from ../shared when present), and a dataset camera
// that names such a file. Malformed files give an InputError naming the file and field.
#include "io/intrinsics_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/core.hpp>

#include "io/dataset_io.h"
#include "problems/errors.h"
#include "test_util.h"

namespace cellcal {
namespace {

using test::TempDir;

void WriteOpenCv(const std::string& path, int n_dist) {
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  fs << "image_width" << 1280 << "image_height" << 720;
  fs << "camera_matrix" << cv::Mat(cv::Matx33d(1001.5, 0, 640.25, 0, 1002.5, 360.75, 0, 0, 1));
  std::vector<double> d = {-0.2, 0.1, 0.001, -0.002, 0.03, 0.01, -0.02, 0.005};
  d.resize(n_dist);
  fs << "distortion_coefficients" << cv::Mat(d).reshape(1, 1);
}

TEST(IntrinsicsFile, OpenCvYamlAndXml) {
  TempDir tmp;
  for (const std::string ext : {"yml", "xml"}) {
    const std::string path = tmp / ("cam." + ext);
    WriteOpenCv(path, 8);
    const CameraIntrinsics in = ReadIntrinsicsFile(path, IntrinsicsFormat::kAuto, path);
    EXPECT_EQ(in.width_px, 1280);
    EXPECT_EQ(in.height_px, 720);
    EXPECT_DOUBLE_EQ(in.fx_px, 1001.5);
    EXPECT_DOUBLE_EQ(in.fy_px, 1002.5);
    EXPECT_DOUBLE_EQ(in.cx_px, 640.25);
    EXPECT_DOUBLE_EQ(in.cy_px, 360.75);
    ASSERT_EQ(in.distortion.size(), 8u);
    EXPECT_DOUBLE_EQ(in.distortion[7], 0.005);
  }
}

TEST(IntrinsicsFile, RosCameraInfo) {
  TempDir tmp;
  const std::string path = tmp / "camera_info.yaml";
  test::WriteFile(
      path,
      "image_width: 640\nimage_height: 480\ncamera_name: arm\n"
      "camera_matrix: {rows: 3, cols: 3, data: [595.4996, 0, 310.64632, 0, 596.40136, 236.42889, 0, 0, 1]}\n"
      "distortion_model: plumb_bob\n"
      "distortion_coefficients: {rows: 1, cols: 5, data: [-0.419815, 0.170359, 0.002695, 0.000189, 0]}\n"
      "rectification_matrix: {rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}\n"
      "projection_matrix: {rows: 3, cols: 4, data: [595.4996, 0, 310.64632, 0, 0, 596.40136, 236.42889, 0, "
      "0, 0, 1, 0]}\n");
  const CameraIntrinsics in = ReadIntrinsicsFile(path, IntrinsicsFormat::kAuto, path);
  EXPECT_DOUBLE_EQ(in.fx_px, 595.4996);
  EXPECT_DOUBLE_EQ(in.cy_px, 236.42889);
  ASSERT_EQ(in.distortion.size(), 5u);
  EXPECT_DOUBLE_EQ(in.distortion[0], -0.419815);
}

TEST(IntrinsicsFile, PublishedOpenCvSampleCalibration) {
  const std::string path =
      std::string(CELLCAL_SHARED_DIR) + "/datasets/real/opencv_chessboard/left_intrinsics.yml";
  if (!std::filesystem::exists(path))
    GTEST_SKIP() << "shared real data not found at " << path << " (a user's clone has none)";
  const CameraIntrinsics in = ReadIntrinsicsFile(path, IntrinsicsFormat::kAuto, path);
  // The values published in the dataset's README.
  EXPECT_NEAR(in.fx_px, 535.91573, 1e-4);
  EXPECT_NEAR(in.fy_px, 535.91573, 1e-4);
  EXPECT_NEAR(in.cx_px, 342.28315, 1e-4);
  EXPECT_NEAR(in.cy_px, 235.57083, 1e-4);
  ASSERT_EQ(in.distortion.size(), 5u);
  EXPECT_NEAR(in.distortion[0], -0.26637261, 1e-7);
  EXPECT_NEAR(in.distortion[4], 0.23839153, 1e-7);
}

TEST(IntrinsicsFile, MalformedFilesNameFileAndField) {
  TempDir tmp;
  const std::string bad_count = tmp / "six.yml";
  WriteOpenCv(bad_count, 6);
  try {
    ReadIntrinsicsFile(bad_count, IntrinsicsFormat::kAuto, bad_count);
    FAIL() << "six coefficients accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("six.yml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("distortion_coefficients"), std::string::npos) << e.what();
  }
  const std::string garbage = tmp / "garbage.yml";
  test::WriteFile(garbage, "%YAML:1.0\n---\ncamera_matrix: [[[\n");
  EXPECT_THROW(ReadIntrinsicsFile(garbage, IntrinsicsFormat::kAuto, garbage), InputError);
  const std::string ros = tmp / "ros.yaml";
  test::WriteFile(ros,
                  "image_width: 640\nimage_height: 480\ncamera_matrix: {rows: 3, cols: 3, data: [1, 2]}\n");
  try {
    ReadIntrinsicsFile(ros, IntrinsicsFormat::kRos, ros);
    FAIL() << "short camera matrix accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("camera_matrix.data"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReadIntrinsicsFile(tmp / "absent.yml", IntrinsicsFormat::kAuto, "absent.yml"), InputError);
}

TEST(IntrinsicsFile, DatasetCameraReadsItsIntrinsicsFile) {
  TempDir tmp;
  WriteOpenCv(tmp / "global.xml", 5);
  test::WriteFile(
      tmp / "cell.yaml",
      "format: 1\ncameras:\n  - {name: cam, mount: world, pixel_noise_px: 0.5, intrinsics_file: {path: "
      "global.xml, format: opencv}}\n"
      "targets:\n  - {name: b, kind: circle_grid, cols: 4, rows: 5, spacing_mm: 20, mount: world}\n");
  test::WriteFile(tmp / "snapshots.csv", "snapshot,session\n0,default\n");
  test::WriteFile(tmp / "observations.csv", "snapshot,camera,target,point,u_px,v_px\n0,cam,b,19,1000,700\n");
  const Dataset d = ReadDataset(tmp.path());
  EXPECT_DOUBLE_EQ(d.cell.cameras[0].intrinsics.fx_px, 1001.5);
  EXPECT_EQ(d.cell.cameras[0].intrinsics.distortion.size(), 5u);
}

}  // namespace
}  // namespace cellcal
