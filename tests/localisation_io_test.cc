// Tests of the localisation's files (io/localisation_io.h): a calibration written and read back, detections
// read back, and every bad field named with its line.
#include "io/localisation_io.h"

#include <gtest/gtest.h>

#include <fstream>

#include "problems/errors.h"
#include "solver/localise/ball_tracking.h"
#include "test_util.h"

namespace cellcal {
namespace {

// The files: a calibration written and read back, detections read back, and every bad field named.
class LocalisationFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    sim = SimulateBallTracking(5, {});
    sim.calibration.cameras[1].on_flange = true;  // one camera on the flange, to need flange poses
    sim.calibration.robot_covariance.diagonal() << 1e-8, 1e-8, 1e-8, 4e-8, 4e-8, 4e-8;
    std::ofstream(dir / "calibration.yaml") << CalibrationYamlText(sim.calibration, {{"scenario", "test"}});
  }
  std::string Write(const std::string& text) {
    std::ofstream(dir / "detections.csv") << text;
    return dir / "detections.csv";
  }
  std::string Error(const std::string& text) {
    const Calibration cal = ReadCalibration(dir / "calibration.yaml");
    try {
      ReadDetections(Write(text), cal);
    } catch (const InputErrors& e) {
      return e.messages().front();
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  test::TempDir dir;
  BallTrackingSimulation sim;
};

TEST_F(LocalisationFiles, CalibrationRoundTrips) {
  const Calibration cal = ReadCalibration(dir / "calibration.yaml");
  ASSERT_EQ(cal.cameras.size(), sim.calibration.cameras.size());
  for (size_t c = 0; c < cal.cameras.size(); ++c) {
    const CalibratedCamera &got = cal.cameras[c], &want = sim.calibration.cameras[c];
    EXPECT_EQ(got.name, want.name);
    EXPECT_EQ(got.on_flange, want.on_flange);
    EXPECT_LT((got.mount_from_camera.translation - want.mount_from_camera.translation).norm(), 1e-15);
    EXPECT_LT(got.mount_from_camera.rotation.angularDistance(want.mount_from_camera.rotation), 1e-15);
    EXPECT_LT((got.covariance - want.covariance).norm(), 1e-20);
    EXPECT_EQ(got.intrinsics, want.intrinsics);
    EXPECT_DOUBLE_EQ(got.pixel_noise_px, want.pixel_noise_px);
  }
  EXPECT_LT((cal.robot_covariance - sim.calibration.robot_covariance).norm(), 1e-20);
}

TEST_F(LocalisationFiles, BadDetectionsAreRefusedNamingLineAndField) {
  const std::string h = "frame,time_s,camera,id,u_px,v_px\n";
  const std::string hf =
      "frame,time_s,camera,id,u_px,v_px,flange_tx_m,flange_ty_m,flange_tz_m,flange_qw,"
      "flange_qx,flange_qy,flange_qz\n";
  EXPECT_NE(Error(h + "0,0,nocam,ball,100,100\n").find("detections.csv:2: camera: 'nocam' is not a camera"),
            std::string::npos);
  EXPECT_NE(Error(h + "0,0,cam_1,ball,100,100\n").find("is on the flange"), std::string::npos);
  EXPECT_NE(Error(h + "0,0,cam_0,ball,100,100\n0,0.5,cam_2,ball,100,100\n").find("detections.csv:3: time_s"),
            std::string::npos);
  EXPECT_NE(Error(h + "0,0,cam_0,ball,100,100\n0,0,cam_0,ball,101,100\n").find("a second detection"),
            std::string::npos);
  EXPECT_NE(Error(h + "0,0,cam_0,ball,900,100\n").find("outside camera cam_0's 640x480 image"),
            std::string::npos);
  EXPECT_NE(Error(h + "-1,0,cam_0,ball,100,100\n").find("frame: expected a frame index"), std::string::npos);
  EXPECT_NE(Error(h + "0,0,cam_0,ball,nan,100\n").find("u_px: expected a finite number"), std::string::npos);
  EXPECT_NE(
      Error(hf + "0,0,cam_1,ball,100,100,0,0,1,2,0,0,0\n").find("flange_qw: expected a unit quaternion"),
      std::string::npos);
  EXPECT_NE(Error("frame,camera,u,v\n").find("header"), std::string::npos);
  EXPECT_NE(Error(h).find("no detections"), std::string::npos);
  EXPECT_EQ(Error(hf + "0,0,cam_1,ball,100,100,0,0,1,1,0,0,0\n0,0,cam_0,ball,100,100,,,,,,,\n"), "");
}

TEST_F(LocalisationFiles, ACalibrationWithoutIntrinsicsOrCamerasIsRefused) {
  std::ofstream(dir / "empty.yaml") << "format: 1\nkind: result\nframes: []\n";
  EXPECT_THROW(
      {
        try {
          ReadCalibration(dir / "empty.yaml");
        } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find("no camera frame"), std::string::npos);
          throw;
        }
      },
      InputError);
  std::ofstream(dir / "nointr.yaml")
      << "format: 1\nkind: result\nframes:\n  - {name: \"camera/a\", kind: camera, parent: \"world\", pose: "
         "{translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}}\n";
  try {
    ReadCalibration(dir / "nointr.yaml");
    ADD_FAILURE() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("intrinsics.cameras.a: missing"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cellcal
