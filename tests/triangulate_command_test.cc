// `cellcal triangulate` and the localisation from a calibration of the engine: a simulated throw end to end
// and its bad input, the corners of OpenCV's real stereo pair 25 mm apart, and a result of `cellcal solve`
// with an arm camera as the calibration.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "io/localisation_io.h"
#include "solver/localise/triangulation.h"
#include "test_util.h"

namespace cellcal {
namespace {

TEST(TriangulateCommand, SimulatedThrowEndToEndAndBadInput) {
  test::TempDir tmp;
  const std::string d = tmp / "throw";
  ASSERT_EQ(test::RunCellcal("simulate --scenario=ball_tracking --cameras=4 --seed=3 --out=" + d).exit_code,
            0);
  const test::RunResult r =
      test::RunCellcal("triangulate --calibration=" + d + "/calibration.yaml --detections=" + d +
                       "/detections.csv --out=" + (tmp / "points.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("27 points"), std::string::npos) << r.out;
  // Every point within 5 sigma (3-D Mahalanobis) of the truth.
  std::ifstream truth(d + "/trajectory_truth.csv"), points(tmp / "points.csv");
  std::string tl, pl;
  std::getline(truth, tl), std::getline(points, pl);
  int n = 0;
  while (std::getline(truth, tl) && std::getline(points, pl)) {
    auto split = [](const std::string& s) {
      std::vector<std::string> v;
      std::stringstream ss(s);
      for (std::string f; std::getline(ss, f, ',');) v.push_back(f);
      return v;
    };
    const auto t = split(tl), p = split(pl);
    ASSERT_EQ(p[3], "point");
    const Eigen::Vector3d e(std::stod(p[4]) - std::stod(t[3]), std::stod(p[5]) - std::stod(t[4]),
                            std::stod(p[6]) - std::stod(t[5]));
    Eigen::Matrix3d c;
    c << std::stod(p[10]), std::stod(p[11]), std::stod(p[12]), std::stod(p[11]), std::stod(p[13]),
        std::stod(p[14]), std::stod(p[12]), std::stod(p[14]), std::stod(p[15]);
    EXPECT_LT(e.dot(c.inverse() * e), 25.0);
    EXPECT_EQ(p[25], "4");
    ++n;
  }
  EXPECT_EQ(n, 27);
  // A detection of a camera the calibration does not have: exit 2, file, line and field named, nothing
  // written.
  std::ofstream(tmp / "bad.csv") << "frame,time_s,camera,id,u_px,v_px\n0,0,cam_9,ball,10,10\n";
  const test::RunResult bad = test::RunCellcal("triangulate --calibration=" + d +
                                               "/calibration.yaml --detections=" + (tmp / "bad.csv") +
                                               " --out=" + (tmp / "bad_points.csv"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.csv:2: camera: 'cam_9' is not a camera of the calibration"), std::string::npos)
      << bad.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "bad_points.csv"));
  EXPECT_EQ(test::RunCellcal("triangulate --calibration=" + (tmp / "none.yaml") +
                             " --detections=" + (tmp / "bad.csv") + " --out=" + (tmp / "p.csv"))
                .exit_code,
            2);
  EXPECT_EQ(test::RunCellcal("simulate --scenario=ball_tracking --cameras=9 --out=" + (tmp / "x")).exit_code,
            2);
  EXPECT_EQ(
      test::RunCellcal("simulate --scenario=ball_tracking --robot_noise_mm=1 --out=" + (tmp / "x")).exit_code,
      2);
  EXPECT_EQ(test::RunCellcal("simulate --scenario=paper_cell --cameras=2 --out=" + (tmp / "x")).exit_code, 2);
  const test::RunResult mc = test::RunCellcal("montecarlo --scenario=ball_tracking --trials=20 --json");
  ASSERT_EQ(mc.exit_code, 0) << mc.err;
  EXPECT_NE(mc.out.find("\"uncertain_cameras\""), std::string::npos);
}

// Real pixels: OpenCV's stereo pair (shared/datasets/real/opencv_chessboard, 13 left and right images of a
// chessboard with 25 mm squares). Each camera's intrinsics by `cellcal intrinsics`, the pair's extrinsics by
// `cellcal solve` (left fixed as world), then every corner triangulated from the two views alone, without the
// board's model: neighbouring corners must lie 25 mm apart, within the pixel part of their covariance.
TEST(TriangulateRealStereo, NeighbouringCornersOfOpenCvsStereoPairAre25MillimetresApart) {
  test::TempDir tmp;
  const std::string why = test::MakeStereoDataset(tmp.path());
  if (why.find("not found") != std::string::npos) GTEST_SKIP() << why;
  ASSERT_EQ(why, "");
  const test::RunResult solve =
      test::RunCellcal("solve --quiet --dataset=" + tmp.path() + " --out=" + (tmp / "result.yaml"));
  ASSERT_EQ(solve.exit_code, 0) << solve.err;
  // The corners as detections of points "c<ID>" at frame = snapshot.
  std::ifstream obs(tmp / "observations.csv");
  std::ofstream det(tmp / "detections.csv");
  det << "frame,time_s,camera,id,u_px,v_px\n";
  for (std::string line; std::getline(obs, line);) {
    if (line.empty() || line[0] == '#' || line.rfind("snapshot", 0) == 0) continue;
    std::stringstream ss(line);
    std::vector<std::string> f;
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    det << f[0] << "," << f[0] << "," << f[1] << ",c" << f[3] << "," << f[4] << "," << f[5] << "\n";
  }
  det.close();
  const Calibration cal = ReadCalibration(tmp / "result.yaml");
  const std::vector<Detection> detections = ReadDetections(tmp / "detections.csv", cal);
  const std::vector<LocalisedPoint> points = Localise(cal, detections, LocalisationOptions());
  std::map<std::pair<long, int>, const TriangulatedPoint*> by_corner;
  for (const LocalisedPoint& p : points) {
    ASSERT_EQ(p.point.status, TriangulatedPoint::Status::kPoint) << p.id << " frame " << p.frame;
    by_corner[{p.frame, std::stoi(p.id.substr(1))}] = &p.point;
  }
  double sum = 0, sum2 = 0, z2 = 0;
  long n = 0;
  for (const auto& [key, a] : by_corner)
    for (const int next : {key.second % 9 < 8 ? key.second + 1 : -1, key.second + 9}) {
      const auto b = by_corner.find({key.first, next});
      if (next < 0 || b == by_corner.end()) continue;
      const Eigen::Vector3d d = a->position_m - b->second->position_m;
      const double e = d.norm() - 0.025;
      // The cameras' part moves both corners alike; the pixels' parts are independent.
      const Eigen::Vector3d u = d.normalized();
      const double var = u.dot((a->covariance_pixels_m2 + b->second->covariance_pixels_m2) * u);
      sum += e, sum2 += e * e, z2 += e * e / var, ++n;
    }
  const double mean_mm = 1e3 * sum / n, rms_mm = 1e3 * std::sqrt(sum2 / n), z = std::sqrt(z2 / n);
  std::printf(
      "%ld neighbouring pairs: distance error mean %.3f mm, RMS %.3f mm; RMS in predicted sigmas %.3f\n", n,
      mean_mm, rms_mm, z);
  EXPECT_GT(n, 1000);
  EXPECT_LT(std::abs(mean_mm), 0.2);
  EXPECT_LT(rms_mm, 1.0);
  EXPECT_GT(z, 0.8);
  EXPECT_LT(z, 1.25);
}

// A result of `cellcal solve` as the calibration: the paper cell's two global cameras and its arm camera on
// the flange, their covariances, pixel and robot noise; a point seen by all three (the arm at a robot pose)
// is recovered exactly, and the arm camera's covariance includes the robot's noise.
TEST(TriangulateFromASolve, PaperCellResultWithItsArmCamera) {
  test::TempDir tmp;
  const test::RunResult solve =
      test::RunCellcal("solve --quiet --dataset=" + std::string(CELLCAL_SOURCE_DIR) +
                       "/datasets/paper_cell --out=" + (tmp / "result.yaml"));
  ASSERT_EQ(solve.exit_code, 0) << solve.err;
  const Calibration cal = ReadCalibration(tmp / "result.yaml");
  ASSERT_EQ(cal.cameras.size(), 3u);
  const int arm = cal.Find("arm"), g0 = cal.Find("global_0"), g1 = cal.Find("global_1");
  ASSERT_GE(arm, 0);
  ASSERT_GE(g0, 0);
  ASSERT_GE(g1, 0);
  EXPECT_TRUE(cal.cameras[arm].on_flange);
  EXPECT_FALSE(cal.cameras[g0].on_flange);
  for (const CalibratedCamera& c : cal.cameras) EXPECT_TRUE(c.has_covariance) << c.name;
  EXPECT_DOUBLE_EQ(cal.cameras[arm].pixel_noise_px, 0.3);
  EXPECT_DOUBLE_EQ(cal.cameras[g0].pixel_noise_px, 1.0);
  EXPECT_NEAR(std::sqrt(cal.robot_covariance(0, 0)), DegToRad(0.01), 1e-12);
  EXPECT_NEAR(std::sqrt(cal.robot_covariance(3, 3)), 1e-4, 1e-12);
  // A point in front of all three: the arm camera above the workspace, looking down at it.
  const Eigen::Vector3d x(0.85, 0.05, 0.25);
  const Pose world_from_camera = LookAt(Eigen::Vector3d(0.9, 0.1, 0.75), x, Eigen::Vector3d(1, 0, 0));
  const Pose world_from_flange = world_from_camera * cal.cameras[arm].mount_from_camera.Inverse();
  std::vector<Detection> detections;
  for (const int c : {g0, g1, arm}) {
    const Pose wc = c == arm ? world_from_camera : cal.cameras[c].mount_from_camera;
    Detection d;
    d.id = "p";
    d.camera = c;
    ASSERT_TRUE(Project(cal.cameras[c].intrinsics, wc.Inverse() * x, &d.uv_px)) << cal.cameras[c].name;
    if (c == arm) d.world_from_flange = world_from_flange;
    detections.push_back(d);
  }
  const std::vector<LocalisedPoint> points = Localise(cal, detections, LocalisationOptions());
  ASSERT_EQ(points.size(), 1u);
  ASSERT_EQ(points[0].point.status, TriangulatedPoint::Status::kPoint) << points[0].point.message;
  EXPECT_LT((points[0].point.position_m - x).norm(), 1e-9);
  const auto views = ViewsOf(cal, {&detections[2]}, LocalisationOptions());
  const Matrix6d without_robot = FlangeCameraCovariance(world_from_flange, cal.cameras[arm].mount_from_camera,
                                                        cal.cameras[arm].covariance, Matrix6d::Zero());
  EXPECT_GT(views[0].pose_covariance.trace(), without_robot.trace());
  // The detections file with the flange columns reads back to the same point.
  std::ofstream(tmp / "det.csv") << DetectionsCsvText(cal, detections);
  const auto read = ReadDetections(tmp / "det.csv", cal);
  ASSERT_TRUE(read[2].world_from_flange);
  EXPECT_LT((Localise(cal, read, LocalisationOptions())[0].point.position_m - x).norm(), 1e-9);
}

}  // namespace
}  // namespace cellcal
