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

// ViSP's camera XML (vpXmlParserCamera), read by its form or declared `format: visp`: the model with
// distortion preferred, kud as OpenCV's k1 (ViSP's u = u0 + px x (1 + kud r^2)); a model ViSP has and OpenCV
// not, a bad number or a missing element refused naming the file, the line and the element.
std::string VispXml(const std::string& models) {
  return "<?xml version=\"1.0\"?>\n<root>\n  <camera>\n    <name>Camera</name>\n"
         "    <image_width>640</image_width>\n    <image_height>480</image_height>\n" +
         models + "  </camera>\n</root>\n";
}

TEST(IntrinsicsFile, VispCameraXml) {
  TempDir tmp;
  const std::string without =
      "    <model>\n      <type>perspectiveProjWithoutDistortion</type>\n      <px>600.5</px>\n"
      "      <py>601.5</py>\n      <u0>320.25</u0>\n      <v0>240.75</v0>\n    </model>\n";
  const std::string with =
      "    <model>\n      <type>perspectiveProjWithDistortion</type>\n      <px>598</px>\n      "
      "<py>599</py>\n"
      "      <u0>321</u0>\n      <v0>241</v0>\n      <kud>-0.125</kud>\n      <kdu>0.13</kdu>\n    "
      "</model>\n";
  test::WriteFile(tmp / "both.xml", VispXml(without + with));
  for (IntrinsicsFormat f : {IntrinsicsFormat::kAuto, IntrinsicsFormat::kVisp}) {
    const CameraIntrinsics in = ReadIntrinsicsFile(tmp / "both.xml", f, "both.xml");
    EXPECT_EQ(in.width_px, 640);
    EXPECT_EQ(in.height_px, 480);
    EXPECT_EQ(in.fx_px, 598);
    EXPECT_EQ(in.fy_px, 599);
    EXPECT_EQ(in.cx_px, 321);
    EXPECT_EQ(in.cy_px, 241);
    ASSERT_EQ(in.distortion.size(), 5u);
    EXPECT_EQ(in.distortion[0], -0.125);
    for (int i = 1; i < 5; ++i) EXPECT_EQ(in.distortion[i], 0.0);
  }
  test::WriteFile(tmp / "plain.xml", VispXml(without));
  const CameraIntrinsics plain = ReadIntrinsicsFile(tmp / "plain.xml", IntrinsicsFormat::kAuto, "plain.xml");
  EXPECT_EQ(plain.fx_px, 600.5);
  EXPECT_EQ(plain.distortion, std::vector<double>(5, 0.0));
  auto refused = [&](const std::string& text, const std::string& expected) {
    test::WriteFile(tmp / "bad.xml", text);
    try {
      ReadIntrinsicsFile(tmp / "bad.xml", IntrinsicsFormat::kAuto, "bad.xml");
      ADD_FAILURE() << "accepted: " << expected;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  std::string bad_px = without;
  bad_px.replace(bad_px.find("600.5"), 5, "six");
  refused(VispXml(bad_px), "bad.xml:9: px: expected a number, got 'six'");
  std::string no_v0 = without;
  no_v0.erase(no_v0.find("      <v0>"), std::string("      <v0>240.75</v0>\n").size());
  refused(VispXml(no_v0), "v0: missing element");
  std::string kannala = without;
  kannala.replace(kannala.find("perspectiveProjWithoutDistortion"), 32, "ProjWithKannalaBrandtDistortion");
  refused(VispXml(kannala), "expected perspectiveProjWithoutDistortion or perspectiveProjWithDistortion");
  // The published ViSP eye-in-hand set's camera file, in place.
  const std::string franka =
      std::string(CELLCAL_SHARED_DIR) + "/datasets/real/visp_eye_in_hand/franka_camera.xml";
  if (!std::filesystem::exists(franka)) GTEST_SKIP() << "shared real data not found: " << franka;
  const CameraIntrinsics f = ReadIntrinsicsFile(franka, IntrinsicsFormat::kAuto, franka);
  EXPECT_EQ(f.fx_px, 607.5931396484375);
  EXPECT_EQ(f.cy_px, 243.25529479980469);
  EXPECT_EQ(f.distortion[0], 0.0);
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
