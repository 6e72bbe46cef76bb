// Tests of the ball-tracking study (solver/localise/ball_tracking.h): the Monte Carlo bound and NEES with the
// report's baseline, the trajectory from rendered frames against the one from simulated pixels, smoothing
// (solver/localise/trajectory_smoother.h) against the raw points, and the simulation's determinism.
#include "solver/localise/ball_tracking.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "detect/ball.h"
#include "problems/errors.h"
#include "problems/parallel.h"
#include "problems/random.h"
#include "solver/localise/trajectory_smoother.h"
#include "solver/localise/triangulation.h"

namespace cellcal {
namespace {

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

}  // namespace
}  // namespace cellcal
