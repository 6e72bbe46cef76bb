// Tests of the localisation (solver/localise/triangulation.h, solver/localise/ball_tracking.h,
// io/localisation_io.h): exact recovery without noise through strong distortion, the pixel part of the
// covariance against a numeric linearisation through OpenCV's own projection, the cameras' part against
// finite differences of the estimator, the flange camera's covariance against finite differences of the pose
// chain, gating, rays, inconsistent pairs, the Monte Carlo bound and NEES, the report's baseline, and the
// files' errors.
#include "solver/localise/triangulation.h"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "detect/ball.h"
#include "io/localisation_io.h"
#include "problems/errors.h"
#include "problems/parallel.h"
#include "problems/random.h"
#include "solver/localise/ball_tracking.h"
#include "solver/localise/time_offset.h"
#include "solver/localise/trajectory_smoother.h"
#include "test_util.h"

namespace cellcal {
namespace {

struct Rig {
  std::vector<CameraIntrinsics> intrinsics;
  std::vector<Pose> poses;  // world_from_camera
};

// Four of the report's cameras around a point near (0, 0, 0.8) m.
Rig MakeRig() {
  Rig rig;
  const Eigen::Vector3d target(0, 0, 0.8);
  const std::vector<Eigen::Vector3d> at = {
      {2.0, -1.0, 1.5}, {-1.8, -1.4, 1.4}, {0.3, 2.2, 1.7}, {1.5, 1.6, 0.6}};
  for (const Eigen::Vector3d& p : at) {
    rig.intrinsics.push_back(ReportCamera());
    rig.poses.push_back(LookAt(p, target, Eigen::Vector3d(0, 0, 1)));
  }
  return rig;
}

std::vector<TriangulationView> ViewsOfPoint(const Rig& rig, const Eigen::Vector3d& x, int cameras) {
  std::vector<TriangulationView> views;
  for (int c = 0; c < cameras; ++c) {
    TriangulationView v;
    v.camera = "cam_" + std::to_string(c);
    v.intrinsics = &rig.intrinsics[c];
    v.world_from_camera = rig.poses[c];
    v.pixel_sigma_px = 0.5 + 0.25 * c;
    EXPECT_TRUE(Project(rig.intrinsics[c], rig.poses[c].Inverse() * x, &v.uv_px));
    views.push_back(v);
  }
  return views;
}

// uv through OpenCV's projectPoints, independent of the project's model.
Eigen::Vector2d OpenCvProject(const CameraIntrinsics& in,
                              const Pose& world_from_camera,
                              const Eigen::Vector3d& x) {
  const Pose cw = world_from_camera.Inverse();
  const Eigen::Vector3d rv = RotationVectorFromQuaternion(cw.rotation);
  const cv::Mat k = (cv::Mat_<double>(3, 3) << in.fx_px, 0, in.cx_px, 0, in.fy_px, in.cy_px, 0, 0, 1);
  std::vector<cv::Point3d> pts = {{x.x(), x.y(), x.z()}};
  std::vector<cv::Point2d> uv;
  cv::projectPoints(pts, cv::Vec3d(rv.x(), rv.y(), rv.z()),
                    cv::Vec3d(cw.translation.x(), cw.translation.y(), cw.translation.z()), k, in.distortion,
                    uv);
  return Eigen::Vector2d(uv[0].x, uv[0].y);
}

TEST(Triangulation, RecoversAPointExactlyWithoutNoiseThroughStrongDistortion) {
  const Rig rig = MakeRig();
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(0.1, -0.2, 0.9), Eigen::Vector3d(-0.4, 0.3, 0.5)}) {
    for (int cameras = 2; cameras <= 4; ++cameras) {
      const TriangulatedPoint p = TriangulatePoint(ViewsOfPoint(rig, x, cameras));
      ASSERT_EQ(p.status, TriangulatedPoint::Status::kPoint) << p.message;
      EXPECT_LT((p.position_m - x).norm(), 1e-9);
      EXPECT_LT(p.rms_px, 1e-6);
      EXPECT_EQ(static_cast<int>(p.used.size()), cameras);
      EXPECT_TRUE(p.gated.empty());
    }
  }
}

TEST(Triangulation, PixelCovarianceIsTheInverseInformationOfOpenCvsProjection) {
  const Rig rig = MakeRig();
  const Eigen::Vector3d x(0.2, 0.1, 0.7);
  const auto views = ViewsOfPoint(rig, x, 3);
  const TriangulatedPoint p = TriangulatePoint(views);
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
  for (const TriangulationView& v : views) {
    Eigen::Matrix<double, 2, 3> j;
    for (int k = 0; k < 3; ++k) {
      const double h = 1e-6;
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(k) * h;
      j.col(k) = (OpenCvProject(*v.intrinsics, v.world_from_camera, x + e) -
                  OpenCvProject(*v.intrinsics, v.world_from_camera, x - e)) /
                 (2 * h);
    }
    information += j.transpose() * j / (v.pixel_sigma_px * v.pixel_sigma_px);
  }
  const Eigen::Matrix3d expected = information.inverse();
  EXPECT_LT((p.covariance_pixels_m2 - expected).norm(), 1e-5 * expected.norm());
  EXPECT_LT(p.covariance_cameras_m2.norm(), 1e-20);  // exact cameras
}

TEST(Triangulation, CameraCovarianceIsTheEstimatorsSensitivityToThePoses) {
  const Rig rig = MakeRig();
  const Eigen::Vector3d x(-0.1, 0.2, 0.85);
  auto views = ViewsOfPoint(rig, x, 3);
  Rng rng(7);
  for (TriangulationView& v : views) {
    Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Zero();
    for (int i = 0; i < 6; ++i)
      for (int k = 0; k < 6; ++k) a(i, k) = rng.Normal() * (i < 3 ? 1e-3 : 2e-3);
    v.pose_covariance = a * a.transpose();
  }
  for (const bool weighted : {false, true}) {
    TriangulationOptions opt;
    opt.weight_by_calibration = weighted;
    const TriangulatedPoint p = TriangulatePoint(views, opt);
    ASSERT_EQ(p.status, TriangulatedPoint::Status::kPoint);
    // dX/d(pose) by moving each camera along each axis of the convention (R' = Exp(theta) R, t' = t + dt)
    // and triangulating the unchanged pixels again.
    Eigen::Matrix3d expected = Eigen::Matrix3d::Zero();
    for (size_t c = 0; c < views.size(); ++c) {
      Eigen::Matrix<double, 3, 6> d;
      for (int k = 0; k < 6; ++k) {
        const double h = 1e-6;
        Eigen::Vector3d x_at[2];
        for (int s = 0; s < 2; ++s) {
          auto moved = views;
          Vector6d delta = Vector6d::Zero();
          delta[k] = s == 0 ? h : -h;
          Pose& pose = moved[c].world_from_camera;
          pose = Pose(QuaternionFromRotationVector(delta.head<3>()) * pose.rotation,
                      pose.translation + delta.tail<3>());
          x_at[s] = TriangulatePoint(moved, opt).position_m;
        }
        d.col(k) = (x_at[0] - x_at[1]) / (2 * h);
      }
      expected += d * views[c].pose_covariance * d.transpose();
    }
    EXPECT_LT((p.covariance_cameras_m2 - expected).norm(), 1e-4 * expected.norm()) << "weighted " << weighted;
    EXPECT_LT((p.covariance_m2 - p.covariance_pixels_m2 - p.covariance_cameras_m2).norm(),
              1e-12 * p.covariance_m2.norm());
  }
}

TEST(Triangulation, FlangeCameraCovarianceFollowsThePoseChain) {
  const Pose world_from_flange(QuaternionFromRotationVector(Eigen::Vector3d(0.3, -1.1, 0.4)),
                               Eigen::Vector3d(0.5, 0.2, 0.9));
  const Pose flange_from_camera(QuaternionFromRotationVector(Eigen::Vector3d(0.0, 0.2, 1.57)),
                                Eigen::Vector3d(0.06, -0.05, 0.08));
  const Pose base = world_from_flange * flange_from_camera;
  // The world-frame error [rotvec(R' R^-1); t' - t] of world_from_camera per perturbation of each input.
  auto error = [&](const Pose& p) {
    Vector6d e;
    e.head<3>() = RotationVectorFromQuaternion(p.rotation * base.rotation.conjugate());
    e.tail<3>() = p.translation - base.translation;
    return e;
  };
  Eigen::Matrix<double, 6, 6> d_hand_eye, d_robot;
  for (int k = 0; k < 6; ++k) {
    const double h = 1e-7;
    Vector6d delta = Vector6d::Zero();
    delta[k] = h;
    const Pose he(QuaternionFromRotationVector(delta.head<3>()) * flange_from_camera.rotation,
                  flange_from_camera.translation + delta.tail<3>());
    d_hand_eye.col(k) = error(world_from_flange * he) / h;
    d_robot.col(k) = error(world_from_flange * ExpPose(delta) * flange_from_camera) / h;
  }
  Matrix6d he_cov = Matrix6d::Zero(), robot_cov = Matrix6d::Zero();
  he_cov.diagonal() << 1e-6, 2e-6, 3e-6, 1e-8, 4e-8, 9e-8;
  robot_cov.diagonal() << 3e-8, 3e-8, 3e-8, 1e-8, 1e-8, 1e-8;
  const Matrix6d expected =
      d_hand_eye * he_cov * d_hand_eye.transpose() + d_robot * robot_cov * d_robot.transpose();
  const Matrix6d got = FlangeCameraCovariance(world_from_flange, flange_from_camera, he_cov, robot_cov);
  EXPECT_LT((got - expected).norm(), 1e-5 * expected.norm());
}

TEST(Triangulation, AnInconsistentViewIsLeftOutAndNamed) {
  const Rig rig = MakeRig();
  const Eigen::Vector3d x(0.0, 0.1, 0.8);
  auto views = ViewsOfPoint(rig, x, 4);
  views[2].uv_px += Eigen::Vector2d(25, -10);
  const TriangulatedPoint p = TriangulatePoint(views);
  ASSERT_EQ(p.status, TriangulatedPoint::Status::kPoint);
  ASSERT_EQ(p.gated.size(), 1u);
  EXPECT_EQ(p.gated[0], 2);
  EXPECT_GT(p.view_error_sigmas[2], 5.0);
  EXPECT_LT((p.position_m - x).norm(), 1e-9);
  // Within the gate, nothing is left out.
  views = ViewsOfPoint(rig, x, 4);
  views[2].uv_px += Eigen::Vector2d(0.5, 0);
  EXPECT_TRUE(TriangulatePoint(views).gated.empty());
}

TEST(Triangulation, TwoViewsThatDisagreeAreFlaggedNotGated) {
  const Rig rig = MakeRig();
  auto views = ViewsOfPoint(rig, Eigen::Vector3d(0.0, 0.1, 0.8), 2);
  views[1].uv_px += Eigen::Vector2d(0, 30);
  const TriangulatedPoint p = TriangulatePoint(views);
  EXPECT_EQ(p.status, TriangulatedPoint::Status::kInconsistent);
  EXPECT_TRUE(p.gated.empty());
  EXPECT_NE(p.message.find("cam_0 and cam_1"), std::string::npos) << p.message;
}

TEST(Triangulation, OneViewIsARayThroughThePoint) {
  const Rig rig = MakeRig();
  const Eigen::Vector3d x(0.3, -0.1, 0.6);
  const TriangulatedPoint p = TriangulatePoint(ViewsOfPoint(rig, x, 1));
  ASSERT_EQ(p.status, TriangulatedPoint::Status::kRay);
  EXPECT_LT((p.position_m - rig.poses[0].translation).norm(), 1e-12);
  EXPECT_NEAR(p.direction.norm(), 1.0, 1e-12);
  EXPECT_LT(p.direction.cross(x - p.position_m).norm(), 1e-9);
  EXPECT_GT(p.direction.dot(x - p.position_m), 0);
}

TEST(Triangulation, ParallelViewsFail) {
  Rig rig = MakeRig();
  rig.poses[1] = rig.poses[0];
  const TriangulatedPoint p = TriangulatePoint(ViewsOfPoint(rig, Eigen::Vector3d(0.0, 0.0, 0.8), 2));
  EXPECT_EQ(p.status, TriangulatedPoint::Status::kFailed);
  EXPECT_FALSE(p.message.empty());
}

// The study of docs/localisation.md: RMSE at the Cramer-Rao bound and an honest covariance, with the cameras
// known and with their calibration uncertainty; the report's pairwise intersection is no better.
TEST(BallTracking, MonteCarloReachesTheBoundWithHonestCovariance) {
  for (const int cameras : {2, 3, 4}) {
    BallTrackingOptions opt;
    opt.cameras = cameras;
    const BallTrackingMonteCarlo mc = RunBallTrackingMonteCarlo(opt, 200, 11);
    for (const LocalisationStatistics* s : {&mc.known_cameras, &mc.uncertain_cameras}) {
      SCOPED_TRACE(std::to_string(cameras) + " cameras, " + (s == &mc.known_cameras ? "known" : "uncertain"));
      EXPECT_EQ(s->failed, 0);
      EXPECT_GE(s->points, 200 * 25);
      EXPECT_LE(s->rmse_mm, 1.1 * s->crb_mm);
      EXPECT_GE(s->anees_per_dof, s->anees_low);
      EXPECT_LE(s->anees_per_dof, s->anees_high);
      EXPECT_GE(s->baseline_rmse_mm, s->rmse_mm);
    }
    EXPECT_GT(mc.uncertain_cameras.crb_mm, mc.known_cameras.crb_mm);
  }
}

// From rendered frames: the detector's error against the true centre's projection (its bias, from the
// perspective of a sphere and the shading, and its scatter), and the trajectory from the detected centres
// against the one from simulated pixels (docs/localisation.md, the error budget).
TEST(BallTracking, RenderedFramesGiveATrajectoryNearTheSimulatedPixelOne) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero(), sum2 = Eigen::Vector2d::Zero();
  double err2_rendered = 0, err2_simulated = 0, bound = 0;
  long n = 0, points = 0;
  for (uint64_t seed = 1; seed <= 2; ++seed) {
    const BallTrackingSimulation sim = SimulateBallTracking(seed, {});
    Calibration known = sim.truth;
    for (CalibratedCamera& c : known.cameras) c.covariance.setZero();
    std::vector<Detection> rendered = sim.detections;
    std::vector<Eigen::Vector2d> error(rendered.size(), Eigen::Vector2d::Constant(1e9));
    ParallelFor(rendered.size(), 0, [&](size_t i) {
      const CalibratedCamera& cam = sim.truth.cameras[rendered[i].camera];
      const Eigen::Vector3d centre = sim.trajectory[rendered[i].frame].position_m;
      const cv::Mat image = RenderBallFrame(cam.intrinsics, cam.mount_from_camera, centre,
                                            sim.options.ball_radius_m, BallAppearance(), seed * 1000 + i);
      const auto found = DetectBall(image, BallDetectorOptions());
      Eigen::Vector2d projected;
      if (!found || !Project(cam.intrinsics, cam.mount_from_camera.Inverse() * centre, &projected)) return;
      error[i] = found->centre_px - projected;
      rendered[i].uv_px = found->centre_px;
    });
    for (const Eigen::Vector2d& e : error) {
      ASSERT_LT(e.norm(), 1e8) << "a ball not found";
      sum += e, sum2 += e.cwiseProduct(e), ++n;
    }
    LocalisationOptions lo;
    lo.camera_uncertainty = false;
    const auto from_rendered = Localise(known, rendered, lo),
               from_simulated = Localise(known, sim.detections, lo);
    ASSERT_EQ(from_rendered.size(), sim.trajectory.size());
    for (size_t k = 0; k < sim.trajectory.size(); ++k) {
      ASSERT_EQ(from_rendered[k].point.status, TriangulatedPoint::Status::kPoint);
      err2_rendered += (from_rendered[k].point.position_m - sim.trajectory[k].position_m).squaredNorm();
      err2_simulated += (from_simulated[k].point.position_m - sim.trajectory[k].position_m).squaredNorm();
      bound += from_simulated[k].point.covariance_m2.trace();
      ++points;
    }
  }
  const Eigen::Vector2d bias = sum / n, rms = (sum2 / n).cwiseSqrt();
  const double rmse_rendered = 1e3 * std::sqrt(err2_rendered / points);
  const double rmse_simulated = 1e3 * std::sqrt(err2_simulated / points);
  std::printf(
      "detector: bias (%.3f, %.3f) px, RMS (%.3f, %.3f) px over %ld detections; trajectory RMSE %.3f mm "
      "from rendered frames, %.3f mm from simulated pixels (predicted %.3f mm)\n",
      bias.x(), bias.y(), rms.x(), rms.y(), n, rmse_rendered, rmse_simulated,
      1e3 * std::sqrt(bound / points));
  EXPECT_LT(bias.norm(), 0.25);
  EXPECT_LT(rms.maxCoeff(), 0.6);
  EXPECT_LE(rmse_rendered, 2.0 * rmse_simulated);
}

// Cameras whose clocks are off by a fraction of a frame: without the offsets the views disagree and the tool
// says so; declared, or estimated from the ball's views, the trajectory is as good as with synchronous
// clocks.
TEST(TrackCommand, TimeOffsetsAreDeclaredOrEstimated) {
  test::TempDir tmp;
  const std::string d = tmp / "throw";
  ASSERT_EQ(test::RunCellcal(
                "simulate --scenario=ball_tracking --seed=2 --time_offset=cam_1:0.012,cam_2:-0.02 --out=" + d)
                .exit_code,
            0);
  ASSERT_EQ(test::RunCellcal("render --dataset=" + d).exit_code, 0);
  const std::string track =
      "track --calibration=" + d + "/calibration.yaml --images=" + d + "/images --out=" + (tmp / "t.csv");
  auto rmse_mm = [&]() {
    std::ifstream truth(d + "/trajectory_truth.csv"), points(tmp / "t.csv");
    std::string tl, pl;
    std::getline(truth, tl), std::getline(points, pl);
    double sum = 0;
    int n = 0;
    while (std::getline(truth, tl) && std::getline(points, pl)) {
      std::vector<std::string> t, p;
      for (auto [line, out] : {std::make_pair(&tl, &t), std::make_pair(&pl, &p)}) {
        std::stringstream ss(*line);
        for (std::string f; std::getline(ss, f, ',');) out->push_back(f);
      }
      if (p[4].empty()) return 1e9;
      for (int k = 0; k < 3; ++k) sum += std::pow(std::stod(p[4 + k]) - std::stod(t[3 + k]), 2);
      ++n;
    }
    return 1e3 * std::sqrt(sum / n);
  };
  const test::RunResult off = test::RunCellcal(track);
  ASSERT_EQ(off.exit_code, 0) << off.err;
  EXPECT_NE(off.err.find("the detections scatter"), std::string::npos) << off.err;
  const double rmse_off = rmse_mm();
  const test::RunResult declared = test::RunCellcal(track + " --time_offset=cam_1:0.012,cam_2:-0.02");
  ASSERT_EQ(declared.exit_code, 0) << declared.err;
  const double rmse_declared = rmse_mm();
  const test::RunResult estimated = test::RunCellcal(track + " --estimate_time_offset");
  ASSERT_EQ(estimated.exit_code, 0) << estimated.err;
  const double rmse_estimated = rmse_mm();
  std::printf("RMSE %.2f mm without the offsets, %.2f declared, %.2f estimated\n%s", rmse_off, rmse_declared,
              rmse_estimated, estimated.out.c_str());
  EXPECT_GT(rmse_off, 5 * rmse_declared);
  EXPECT_LT(rmse_estimated, 1.2 * rmse_declared);
  for (const auto& [camera, truth] : {std::make_pair("cam_1", 0.012), std::make_pair("cam_2", -0.02)}) {
    const size_t at = estimated.out.find(std::string("time offset of ") + camera + " against cam_0: ");
    ASSERT_NE(at, std::string::npos) << estimated.out;
    std::stringstream ss(estimated.out.substr(estimated.out.find(": ", at) + 2));
    double value = 0, sigma = 0;
    std::string s, pm;
    ss >> value >> s >> pm >> sigma;
    EXPECT_LT(std::abs(value - truth), std::max(3 * sigma, 1e-4))
        << camera << " " << value << " +- " << sigma;
    EXPECT_LT(sigma, 0.002);
  }
}

TEST(TimeOffset, FindsTheMinimumAndRefusesAFlatCost) {
  // A quadratic chi-square around 0.0137 s over 20 instants with curvature 1e5 per s^2 per instant.
  const TimeOffsetEstimate e = EstimateTimeOffset(
      [](double t, long* n) {
        *n = 20;
        return 20 * (1.0 + 1e5 * (t - 0.0137) * (t - 0.0137));
      },
      0.0, 1.0 / 30);
  ASSERT_TRUE(e.found) << e.message;
  EXPECT_NEAR(e.offset_s, 0.0137, 1e-6);
  EXPECT_NEAR(e.sigma_s, std::sqrt(2.0 / (20 * 2e5)), 1e-6);
  const TimeOffsetEstimate flat = EstimateTimeOffset(
      [](double, long* n) {
        *n = 20;
        return 20.0;
      },
      0.0, 1.0 / 30);
  EXPECT_FALSE(flat.found);
  const TimeOffsetEstimate edge = EstimateTimeOffset(
      [](double t, long* n) {
        *n = 20;
        return 20 * (1.0 + (t - 3.0) * (t - 3.0));
      },
      0.0, 1.0 / 30);
  EXPECT_FALSE(edge.found);
  EXPECT_NE(edge.message.find("edge"), std::string::npos);
}

// Smoothing reduces the pixels' part of the error, and its covariance says by how much.
TEST(BallTracking, SmoothingReducesThePixelError) {
  double raw2 = 0, smooth2 = 0, raw_predicted = 0, smooth_predicted = 0, nees = 0;
  long n = 0;
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    BallTrackingOptions opt;
    opt.frames = 60;  // a long track: the ball falls out of some views at the end
    const BallTrackingSimulation sim = SimulateBallTracking(seed, opt);
    LocalisationOptions lo;
    lo.camera_uncertainty = false;
    std::map<long, const TriangulatedPoint*> raw;
    const auto points = Localise(sim.truth, sim.detections, lo);
    for (const LocalisedPoint& p : points)
      if (p.point.status == TriangulatedPoint::Status::kPoint) raw[p.frame] = &p.point;
    const auto smoothed = SmoothTrajectory(points, SmootherOptions());
    ASSERT_EQ(smoothed.size(), raw.size());
    for (const SmoothedPoint& s : smoothed) {
      const Eigen::Vector3d truth = sim.trajectory[s.frame].position_m;
      const TriangulatedPoint& r = *raw.at(s.frame);
      raw2 += (r.position_m - truth).squaredNorm();
      raw_predicted += r.covariance_m2.trace();
      const Eigen::Vector3d e = s.position_m - truth;
      smooth2 += e.squaredNorm();
      smooth_predicted += s.covariance_m2.trace();
      nees += e.dot(s.covariance_m2.inverse() * e);
      ++n;
    }
  }
  const double raw = std::sqrt(raw2 / n), smooth = std::sqrt(smooth2 / n);
  std::printf("RMSE %.3f mm raw, %.3f mm smoothed (predicted %.3f, %.3f); smoothed ANEES/dof %.3f\n",
              1e3 * raw, 1e3 * smooth, 1e3 * std::sqrt(raw_predicted / n),
              1e3 * std::sqrt(smooth_predicted / n), nees / (3.0 * n));
  EXPECT_LT(smooth, 0.9 * raw);
  EXPECT_LT(smooth_predicted, raw_predicted);
  EXPECT_GT(nees / (3.0 * n), 0.7);  // the smoother's covariance is not overconfident by much
  EXPECT_LT(nees / (3.0 * n), 1.5);
}

TEST(BallTracking, SimulationIsDeterministicAndSeesTheBallInEveryCamera) {
  const BallTrackingSimulation a = SimulateBallTracking(3, {}), b = SimulateBallTracking(3, {});
  ASSERT_EQ(a.detections.size(), b.detections.size());
  EXPECT_EQ(a.detections.size(), 81u);  // 27 frames x 3 cameras
  for (size_t i = 0; i < a.detections.size(); ++i) EXPECT_EQ(a.detections[i].uv_px, b.detections[i].uv_px);
  BallTrackingOptions bad;
  bad.cameras = 7;
  EXPECT_THROW(SimulateBallTracking(1, bad), InputError);
}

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

}  // namespace
}  // namespace cellcal

namespace cellcal {
namespace {

// track end to end: simulated, rendered, tracked from folders and from videos, smoothed; and its bad input.
TEST(TrackCommand, RenderedThrowFromFoldersAndVideos) {
  test::TempDir tmp;
  const std::string d = tmp / "throw";
  ASSERT_EQ(test::RunCellcal("simulate --scenario=ball_tracking --seed=4 --out=" + d).exit_code, 0);
  ASSERT_EQ(test::RunCellcal("render --dataset=" + d).exit_code, 0);
  const std::string cal = " --calibration=" + d + "/calibration.yaml";
  const test::RunResult r =
      test::RunCellcal("track" + cal + " --images=" + d + "/images --smooth --out=" + (tmp / "track.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("27 of 27 instants paired, 27 triangulated"), std::string::npos) << r.out;
  for (const char* f : {"track.csv", "track_detections.csv", "track_smoothed.csv"})
    EXPECT_TRUE(std::filesystem::exists(tmp / f)) << f;
  // The same frames as two MJPEG videos.
  for (const char* cam : {"cam_0", "cam_1"}) {
    cv::VideoWriter w(tmp / (std::string(cam) + ".avi"), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30,
                      cv::Size(640, 480));
    ASSERT_TRUE(w.isOpened());
    for (int k = 0; k < 27; ++k) {
      char name[32];
      std::snprintf(name, sizeof(name), "/frame_%04d.png", k);
      w.write(cv::imread(d + "/images/" + cam + name));
    }
  }
  const test::RunResult v =
      test::RunCellcal("track" + cal + " --images=cam_0=" + (tmp / "cam_0.avi") +
                       ",cam_1=" + (tmp / "cam_1.avi") + " --out=" + (tmp / "video.csv"));
  ASSERT_EQ(v.exit_code, 0) << v.err;
  EXPECT_NE(v.out.find("27 of 27 instants paired, 27 triangulated"), std::string::npos) << v.out;
  // Bad input: exit 2, naming what is wrong, nothing written.
  auto fails_with = [&](const std::string& args, const std::string& message) {
    const test::RunResult b = test::RunCellcal("track" + cal + " --out=" + (tmp / "bad.csv") + " " + args);
    EXPECT_EQ(b.exit_code, 2) << args;
    EXPECT_NE(b.err.find(message), std::string::npos) << args << "\n" << b.err;
    EXPECT_FALSE(std::filesystem::exists(tmp / "bad.csv"));
  };
  fails_with("--images=cam_0=" + d + "/images/cam_0,cam_7=" + d + "/images/cam_1",
             "'cam_7' is not a camera of the calibration");
  std::ofstream(tmp / "broken.avi") << "not a video";
  fails_with("--images=cam_0=" + (tmp / "broken.avi") + ",cam_1=" + d + "/images/cam_1", "broken.avi");
  fails_with("--images=" + d + "/images --time_offset=cam_1:5,cam_2:5", "overlaps in time with the frames");
  fails_with("--images=" + d + "/images --hsv_low=300,0,0", "--hsv_low=300,0,0: expected H,S,V");
  fails_with("--images=cam_0=" + d + "/images/cam_0", "needs two or more");
  // The plot script, where python3-matplotlib is installed.
  const std::string python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  if (std::system((python + " -c 'import matplotlib' 2>/dev/null").c_str()) != 0) {
    std::printf("skipping tools/plot_track.py: python3-matplotlib is not installed\n");
    return;
  }
  const std::string plot =
      python + " " + CELLCAL_SOURCE_DIR + "/tools/plot_track.py --points=" + (tmp / "track.csv") +
      " --detections=" + (tmp / "track_detections.csv") + " --smoothed=" + (tmp / "track_smoothed.csv") +
      " --truth=" + d + "/trajectory_truth.csv --out=" + (tmp / "track.svg");
  ASSERT_EQ(std::system(plot.c_str()), 0);
  std::ifstream svg(tmp / "track.svg");
  std::stringstream text;
  text << svg.rdbuf();
  EXPECT_NE(text.str().find("<svg"), std::string::npos);
  EXPECT_NE(text.str().find("cam_2: 2-D track"), std::string::npos);
}

}  // namespace
}  // namespace cellcal

namespace cellcal {
namespace {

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

}  // namespace
}  // namespace cellcal

namespace cellcal {
namespace {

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
